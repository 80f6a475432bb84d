"""What dronegame's Python helpers (plot.py, view.py) share: the error they stop with on bad or
damaged input (exit 2, one line), and reading a run directory's JSON files. Installed next to
them (share/dronegame/)."""
import json
import sys


class BadInput(Exception):
    pass


def load_json(path):
    try:
        with open(path) as f:
            return json.load(f)
    except (ValueError, UnicodeDecodeError) as e:
        raise BadInput(f"{path}: not valid JSON: damaged or truncated ({str(e)[:120]})")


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


def check_row_widths(path, header, rows):
    """Every row has the header's fields."""
    for n, r in enumerate(rows, start=2):
        check_row_width(path, header, r, n)


def run_main(name, main):
    """Runs main(); bad or damaged input ends with a one-line error and exit 2, never a traceback."""
    try:
        main()
    except BadInput as e:
        print(f"dronegame {name}: error: {e}", file=sys.stderr)
        sys.exit(2)
    except (ValueError, TypeError, KeyError, IndexError, AttributeError, UnicodeDecodeError, OSError) as e:
        # A file of the directory is damaged or truncated (a killed run, a copy cut short).
        where = sys.argv[1] if len(sys.argv) > 1 else "the directory"
        print(f"dronegame {name}: error: {where}: a file is damaged or truncated "
              f"({type(e).__name__}: {str(e)[:120]})", file=sys.stderr)
        sys.exit(2)
