"""What dronegame's Python helpers (plot.py, view.py, the table reports) share: the error they
stop with on bad or damaged input (exit 2, one line), and reading a run directory's JSON files
and a sweep's table. Installed next to them (share/dronegame/). Standard library only."""
import csv
import io
import json
import math
import os
import sys


class BadInput(Exception):
    pass


def load_json(path):
    try:
        with open(path) as f:
            return json.load(f)
    except (ValueError, UnicodeDecodeError, RecursionError) as e:
        # (RecursionError: brackets nested some thousand deep, which no file of ours holds)
        raise BadInput(f"{path}: not valid JSON: damaged or truncated ({type(e).__name__}: {str(e)[:120]})")


# What the helpers read of a run's summary.json (docs/outputs.md), by shape: a file whose fields
# have other shapes (a hand edit, another program's JSON) is refused naming the file and field,
# not met later as a KeyError with no file named.
SUMMARY_OBJECTS = ("separation", "obstacle_events", "solver", "comm", "flow")
SUMMARY_NUMBERS = ("sim_time_s", "wall_time_s", "min_distance_m", "min_distance_time_s", "min_distance_between_groups_m",
                   "min_obstacle_distance_m", "avg_speed_desired_mps", "mean_passage_speed_mps", "crossings",
                   "mean_delay_s", "max_delay_s", "throughput_per_s", "lane_index_at_crossings", "peak_accel_mps2",
                   "separation_events", "separation_total_s", "worst_separation_m")


def is_number(v):
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def load_summary(path, required=()):
    """A run's summary.json (load_json), its shape checked for what the helpers read: an object
    with `drones` (a count), `scenario` (a text), `complete` (true or false), `separation` (an
    object with `events`, a count or null), the other objects named in SUMMARY_OBJECTS objects
    where present and the figures in SUMMARY_NUMBERS numbers or null; the fields in `required`
    (the caller's) there. Anything else is BadInput."""
    s = load_json(path)
    if not isinstance(s, dict):
        raise BadInput(f"{path}: not a run's summary (a JSON object is expected): damaged")

    def bad(field, value, what):
        raise BadInput(f"{path}: {field} is {json.dumps(value)[:40]}, {what}: damaged")
    checks = (("drones", lambda v: is_number(v) and isinstance(v, int) and v >= 0, "not a count"),
              ("scenario", lambda v: isinstance(v, str), "not a text"),
              ("complete", lambda v: isinstance(v, bool), "not true or false"),
              ("separation", lambda v: isinstance(v, dict), "not an object"))
    for key in required:
        if key not in s:
            raise BadInput(f"{path}: no field {key}: not a run's summary, or damaged")
    for key, ok, what in checks:
        if key not in s:
            raise BadInput(f"{path}: no field {key}: not a run's summary, or damaged")
        if not ok(s[key]):
            bad(key, s[key], what)
    for key in SUMMARY_OBJECTS:
        if key in s and not isinstance(s[key], dict):
            bad(key, s[key], "not an object")
    for key in SUMMARY_NUMBERS:
        if key in s and s[key] is not None and not (is_number(s[key]) and math.isfinite(s[key])):
            bad(key, s[key], "not a finite number")
    events = s["separation"].get("events")
    if events is not None and not (is_number(events) and isinstance(events, int) and events >= 0):
        bad("separation.events", events, "not a count")
    return s


def check_ends_whole(path):
    """A CSV dronegame wrote ends with a whole line (its rows are written whole, a killed run's
    too): a file that does not was cut short or damaged since, and its last row may be a torn
    one that still parses (a number cut in its digits)."""
    with open(path, "rb") as f:
        f.seek(0, 2)
        if f.tell() == 0:
            return
        f.seek(-1, 2)
        if f.read(1) != b"\n":
            raise BadInput(f"{path}: does not end with a whole line (cut short or damaged)")


def check_row_width(path, header, row, line):
    """A row (file line `line`) has the header's fields."""
    if len(row) != len(header):
        raise BadInput(f"{path}: line {line} has {len(row)} fields, the header {len(header)} (damaged)")


def check_numbers(path, header, records, numeric):
    """The `numeric` columns (those in the header) hold numbers or nothing in every record
    ((line, row), as csv_records yields them): a value that is not one is damage, named with its
    file and line (a report would otherwise fail on it later, when it no longer knows which file
    the row came from)."""
    wanted = set(numeric)
    cols = [(i, c) for i, c in enumerate(header) if c in wanted]
    for n, r in records:
        for i, c in cols:
            v = r[i]
            if v == "":
                continue
            try:
                x = float(v)
            except ValueError:
                raise BadInput(f"{path}: line {n}: {c} is {v[:40]!r}, not a number: damaged")
            # (dronegame writes a value that is not applicable as an empty cell, never NaN or
            # inf: docs/outputs.md)
            if not math.isfinite(x):
                raise BadInput(f"{path}: line {n}: {c} is {v[:40]!r}, not a finite number: damaged")


def csv_records(path, backslash_escapes=False):
    """A CSV dronegame wrote, read as it goes: yields its header, then (line, row) for each row
    (a list of the header's width: check_row_width as it comes), the file's whole last line
    checked first (check_ends_whole). An empty file, and damage the csv module itself stops at
    (a field of megabytes of zero bytes, what a power loss can leave; bytes that are no UTF-8),
    are BadInput naming the file. `backslash_escapes`: table.csv's quoting (a swept text with \"
    inside, as the sweep writes it). plot.py, view.py and the reports read every CSV through it."""
    check_ends_whole(path)
    try:
        with open(path, newline="") as f:
            reader = csv.reader(f, escapechar="\\", doublequote=False) if backslash_escapes else csv.reader(f)
            header = next(reader, None)
            if header is None:
                raise BadInput(f"{path}: empty file (no header)")
            yield header
            for r in reader:
                # (the line the record ends on: a quoted field may hold a line break)
                check_row_width(path, header, r, reader.line_num)
                yield reader.line_num, r
    except (UnicodeDecodeError, csv.Error) as e:
        raise BadInput(f"{path}: not a readable CSV: damaged ({type(e).__name__}: {str(e)[:120]})")


def read_csv_rows(path, numeric=(), backslash_escapes=False):
    """A CSV dronegame wrote (csv_records), whole, as (header, rows): rows as lists, the
    `numeric` columns numbers or empty (check_numbers)."""
    records = csv_records(path, backslash_escapes)
    header = next(records)
    numbered = list(records)
    check_numbers(path, header, numbered, numeric)
    return header, [r for _, r in numbered]


def read_csv_dicts(path, numeric=()):
    """read_csv_rows' rows as dicts of the header's names."""
    header, body = read_csv_rows(path, numeric)
    return [dict(zip(header, r)) for r in body]


def run_main(name, main):
    """Runs main(); bad or damaged input ends with a one-line error and exit 2, never a traceback.
    What main() prints goes out once it returned: a report refused halfway (a column that is no
    number, a damaged file) prints nothing but its error, never half a table."""
    out, buffered = sys.stdout, io.StringIO()
    try:
        sys.stdout = buffered
        try:
            main()
        except (SystemExit, KeyboardInterrupt):
            # (--help, or Ctrl-C: what was printed goes out, as it did unbuffered)
            sys.stdout = out
            out.write(buffered.getvalue())
            raise
        finally:
            sys.stdout = out
        out.write(buffered.getvalue())
        out.flush()  # (here, where a reader gone is caught, not at the interpreter's exit)
    except BrokenPipeError:
        # A reader of the output that stopped early (`| head`, `| true`): the files are written
        # whole, only the lines printed about them are lost.
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        sys.exit(0)
    except BadInput as e:
        print(f"dronegame {name}: error: {e}", file=sys.stderr)
        sys.exit(2)
    except (csv.Error, ArithmeticError, RecursionError, ValueError, TypeError, KeyError, IndexError,
            AttributeError, UnicodeDecodeError, OSError) as e:
        if isinstance(e, OSError) and e.filename is not None:
            # A file that cannot be read or written (a picture's directory that cannot be made):
            # the file and the reason, not "damaged".
            print(f"dronegame {name}: error: {e.filename}: {e.strerror}", file=sys.stderr)
            sys.exit(2)
        # A file of the directory is damaged or truncated (a killed run, a copy cut short).
        where = sys.argv[1] if len(sys.argv) > 1 else "the directory"
        print(f"dronegame {name}: error: {where}: a file is damaged or truncated "
              f"({type(e).__name__}: {str(e)[:120]})", file=sys.stderr)
        sys.exit(2)


def read_table(path, required, report, numeric=()):
    """A whole, unsharded sweep's table (path: the sweep's directory or its table.csv) as
    (directory, header, rows): rows as dicts, every run complete, the `required` columns there,
    the `numeric` ones numbers or empty.
    `report` names the caller's report, for the messages. Anything else is BadInput: a report of
    an interrupted sweep, or of one shard, would read part of a sweep as the whole (a run stopped
    before the encounter, or never begun, averaged with the others)."""
    if not os.path.exists(path):
        raise BadInput(f"{path}: no such file or directory (give the {report} sweep's directory or its table.csv)")
    if os.path.isdir(path):
        d, table = path, os.path.join(path, "table.csv")
    else:
        d, table = os.path.dirname(path) or ".", path
    if not os.path.isfile(table):
        raise BadInput(f"{table}: no such file (give the {report} sweep's directory or its table.csv)")
    # (table.csv quotes a swept text with \" inside, as the sweep writes it; plot.py reads it so)
    header, body = read_csv_rows(table, numeric, backslash_escapes=True)
    missing = [c for c in required if c not in header]
    if missing:
        raise BadInput(f"{table}: no column {missing[0]}: not the {report} sweep's table")
    if "run" not in header or "seed" not in header or "complete" not in header:
        raise BadInput(f"{table}: no run, seed or complete column: not a sweep's table")
    rows = [dict(zip(header, r)) for r in body]
    if not rows:
        raise BadInput(f"{table}: no runs")
    # An interrupted sweep's table marks its runs (complete = false; a run never begun has no
    # figures): a report of it would compare unlike runs.
    partial = [r["run"] for r in rows if r["complete"] != "true"]
    if partial:
        raise BadInput(f"{table}: {len(partial)} runs did not complete (first: {partial[0]}); "
                       "resume the sweep (dronegame sweep ... --resume)")
    shard_file = os.path.join(d, "shard.json")
    if os.path.isfile(shard_file):
        shard = load_json(shard_file)
        if shard.get("n", 1) != 1:
            raise BadInput(f"{d}: shard {shard.get('k')} of {shard.get('n')} of a sweep: merge the shards first (dronegame merge)")
    return d, header, rows


def steps_above(rows):
    """A cell's count of control steps whose Nash gap is above the tolerance (gap_unconverged_steps,
    summed over its runs), with its diverged steps beside it when there are any: a diverged step is
    counted in gap_unconverged_steps too when its gap is above the tolerance, so the two are not
    added (a sum counted such steps twice: 200 of 100 steps)."""
    above = sum(int(float(r["gap_unconverged_steps"])) for r in rows)
    diverged = sum(int(float(r["diverged_steps"])) for r in rows)
    return f"{above}" + (f" ({diverged} diverged)" if diverged else "")


def first_copies(points, done=None):
    """Which runs of a sweep count, by index: the first run of each point (case, swept values,
    seed; a sweep's `vary` axes each run the base point again, the same figures, which would
    count as more seeds), a completed one where there is one (`done`: each run's complete flag;
    an interrupted sweep may have stopped the first copy and completed a later one)."""
    done = done if done is not None else [True] * len(points)
    kept, seen = [False] * len(points), set()
    for i in sorted(range(len(points)), key=lambda i: not done[i]):
        if points[i] not in seen:
            seen.add(points[i])
            kept[i] = True
    return kept


def distinct_runs(header, rows):
    """Each distinct run once (first_copies)."""
    keys = header[1:header.index("seed") + 1]  # case, the swept keys, the seed
    kept = first_copies([tuple(r[k] for k in keys) for r in rows])
    return [r for r, k in zip(rows, kept) if k]


def read_sweep(path, required, report, swept, numeric=()):
    """read_table's rows, each distinct run once (distinct_runs), and the summary.json of its
    first run (scenario, drones: the same in every run, as only the keys in `swept` may be swept:
    another swept key, or cases, would put runs of different configs in one cell as if they were
    seeds). Anything else is BadInput."""
    d, header, rows = read_table(path, required, report, numeric)
    keys = header[1:header.index("seed")]  # case, the swept keys
    unknown = [k for k in keys if k not in swept]
    if unknown:
        raise BadInput(f"{d}/table.csv: swept {unknown[0]}, which the {report} report does not tell apart "
                       f"(it sweeps only {', '.join(swept)} and seeds)")
    distinct = distinct_runs(header, rows)
    summary_file = os.path.join(d, "runs", rows[0]["run"], "summary.json")
    if not os.path.isfile(summary_file):
        raise BadInput(f"{summary_file}: no such file (the sweep's run directories are needed beside its table)")
    return distinct, load_summary(summary_file)
