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
