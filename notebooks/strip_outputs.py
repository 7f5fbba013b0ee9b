#!/usr/bin/env python3
"""Strip or check the outputs of Jupyter notebooks (standard library only).

Notebooks are committed without outputs: the figures are rebuilt by
`notebooks/run.sh`, and outputs in git would carry stale numbers, machine
paths and megabytes of base64 PNG.

    strip_outputs.py NOTEBOOK...          strip in place (outputs, execution
                                          counts, execution metadata)
    strip_outputs.py --check NOTEBOOK...  exit 1, naming each notebook and
                                          cell, if any still carries outputs

With no NOTEBOOK, every notebooks/*.ipynb beside this script is used.
"""
import json
import pathlib
import sys


def problems(nb):
    """Describe every leftover output of a parsed notebook."""
    found = []
    for i, cell in enumerate(nb.get("cells", [])):
        if cell.get("cell_type") != "code":
            continue
        if cell.get("outputs"):
            found.append(f"cell {i}: {len(cell['outputs'])} output(s)")
        if cell.get("execution_count") is not None:
            found.append(f"cell {i}: execution_count = {cell['execution_count']}")
        if "execution" in cell.get("metadata", {}):
            found.append(f"cell {i}: execution metadata")
    return found


def strip(nb):
    for cell in nb.get("cells", []):
        if cell.get("cell_type") == "code":
            cell["outputs"] = []
            cell["execution_count"] = None
            cell.get("metadata", {}).pop("execution", None)
    nb.get("metadata", {}).pop("widgets", None)
    return nb


def main(argv):
    check = "--check" in argv
    paths = [pathlib.Path(a) for a in argv if a != "--check"]
    if not paths:
        paths = sorted(pathlib.Path(__file__).resolve().parent.glob("*.ipynb"))
    status = 0
    for path in paths:
        try:
            nb = json.loads(path.read_text(encoding="utf-8"))
        except (OSError, json.JSONDecodeError) as e:
            print(f"{path}: cannot read notebook: {e}", file=sys.stderr)
            status = 1
            continue
        if check:
            for p in problems(nb):
                print(f"{path}: {p}; strip it with notebooks/strip_outputs.py", file=sys.stderr)
                status = 1
        else:
            text = json.dumps(strip(nb), indent=1, ensure_ascii=False) + "\n"
            if text != path.read_text(encoding="utf-8"):
                path.write_text(text, encoding="utf-8")
                print(f"stripped {path}")
    if check and status == 0:
        print(f"{len(paths)} notebook(s) without outputs")
    return status


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
