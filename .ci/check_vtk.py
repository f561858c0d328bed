#!/usr/bin/env python3
"""Opens every VTK file under the given folders with VTK's own readers (the `vtk` package).

    python3 .ci/check_vtk.py DIR [DIR ...]     # every .vtk, .vtu and .pvd below DIR
    python3 .ci/check_vtk.py --self-test       # the checker catches broken files

A file fails when the reader reports an error or a warning, when the point or cell counts
differ from what the file announces, or (for `.vtu`) when an expected array is missing; a
`.pvd` fails when a frame it lists is missing or fails, or when its times decrease. Exit
status 1 when any file failed or none was found. Only the IO modules of VTK are imported,
so no display or OpenGL library is needed.
"""

import os
import re
import sys
import tempfile
import xml.etree.ElementTree as ET

from vtkmodules.vtkCommonCore import (
    vtkCommand,
    vtkLogger,
    vtkOutputWindow,
    vtkStringOutputWindow,
)
from vtkmodules.vtkIOLegacy import vtkDataSetReader
from vtkmodules.vtkIOXML import vtkXMLUnstructuredGridReader

# Messages that do not go through a reader's observer land here instead of on the terminal.
_WINDOW = vtkStringOutputWindow()
vtkOutputWindow.SetInstance(_WINDOW)
vtkLogger.SetStderrVerbosity(vtkLogger.VERBOSITY_OFF)

POINT_ARRAYS = ["id", "radius", "phase", "displacement", "velocity", "damage", "broken_elements"]
CELL_ARRAYS = ["kind", "normal_force", "shear_force", "broken_elements"]


def _read(reader, path):
    """Runs `reader` on `path`; returns (output, messages)."""
    messages = []

    def catch(obj, event):
        messages.append(f"{event} from {obj.GetClassName()}")

    for event in (vtkCommand.ErrorEvent, vtkCommand.WarningEvent):
        reader.AddObserver(event, catch)
    before = _WINDOW.GetOutput()
    reader.SetFileName(path)
    reader.Update()
    after = _WINDOW.GetOutput()
    if after != before:
        messages.append(after[len(before):].strip())
    return reader.GetOutput(), messages


def check_legacy(path):
    with open(path, "rb") as f:
        head = f.read(4096).decode("utf-8", "replace").split("\n")
    problems = []
    if len(head) < 5 or not head[0].startswith("# vtk DataFile Version"):
        problems.append("no legacy VTK header")
    if len(head) > 1 and len(head[1].encode()) > 255:
        problems.append("title longer than 255 bytes")
    m = re.search(r"^POINTS (\d+) ", "\n".join(head), re.M)
    announced = int(m.group(1)) if m else None
    out, messages = _read(vtkDataSetReader(), path)
    problems += messages
    if announced is None:
        problems.append("no POINTS line")
    elif out is None or out.GetNumberOfPoints() != announced:
        got = None if out is None else out.GetNumberOfPoints()
        problems.append(f"{got} points read, {announced} announced")
    return problems


def check_vtu(path):
    out, problems = _read(vtkXMLUnstructuredGridReader(), path)
    if out is None:
        return problems + ["no output"]
    text = open(path, "rb").read(2048).decode("utf-8", "replace")
    m = re.search(r'NumberOfPoints="(\d+)" NumberOfCells="(\d+)"', text)
    if not m:
        problems.append("no Piece header")
    else:
        n, c = int(m.group(1)), int(m.group(2))
        if (out.GetNumberOfPoints(), out.GetNumberOfCells()) != (n, c):
            problems.append(
                f"{out.GetNumberOfPoints()} points, {out.GetNumberOfCells()} cells read; "
                f"{n}, {c} announced"
            )
    for kind, data, names, tuples in [
        ("point", out.GetPointData(), POINT_ARRAYS, out.GetNumberOfPoints()),
        ("cell", out.GetCellData(), CELL_ARRAYS, out.GetNumberOfCells()),
    ]:
        for name in names:
            a = data.GetArray(name)
            if a is None:
                problems.append(f"{kind} array {name} missing")
            elif a.GetNumberOfTuples() != tuples:
                problems.append(f"{kind} array {name}: {a.GetNumberOfTuples()} tuples")
    return problems


def check_pvd(path):
    problems = []
    try:
        root = ET.parse(path).getroot()
    except ET.ParseError as e:
        return [f"not XML: {e}"]
    if root.get("type") != "Collection":
        problems.append("not a VTK Collection")
    sets = root.findall("./Collection/DataSet")
    if not sets:
        problems.append("no DataSet")
    times = []
    base = os.path.dirname(path)
    for ds in sets:
        times.append(float(ds.get("timestep", "nan")))
        frame = os.path.join(base, ds.get("file", ""))
        if not os.path.isfile(frame):
            problems.append(f"frame {ds.get('file')} missing")
            continue
        problems += [f"{ds.get('file')}: {p}" for p in check_vtu(frame)]
    if any(not (b >= a) for a, b in zip(times, times[1:])):
        problems.append("times decrease (or are not numbers)")
    return problems


CHECKS = {".vtk": check_legacy, ".vtu": check_vtu, ".pvd": check_pvd}


def check_tree(folders):
    counts = {k: 0 for k in CHECKS}
    failed = 0
    for folder in folders:
        for root, _, names in os.walk(folder):
            for name in sorted(names):
                ext = os.path.splitext(name)[1]
                if ext not in CHECKS:
                    continue
                path = os.path.join(root, name)
                problems = CHECKS[ext](path)
                counts[ext] += 1
                if problems:
                    failed += 1
                    print(f"FAIL {path}: " + "; ".join(problems))
    total = sum(counts.values())
    print(
        f"check_vtk: {counts['.vtk']} legacy, {counts['.vtu']} vtu, {counts['.pvd']} pvd "
        f"files opened"
    )
    print(f"{total - failed} passed, {failed} failed")
    return 0 if total > 0 and failed == 0 else 1


def self_test():
    """The findings of issue #17 (empty sets, a title with a newline) must fail, the fixed
    form of an empty set must pass."""
    bad_empty = "# vtk DataFile Version 3.0\nt\nASCII\nDATASET POLYDATA\nPOINTS 0 double\nVERTICES 0 0\n"
    bad_title = "# vtk DataFile Version 3.0\nline one\nline two\nASCII\nDATASET POLYDATA\nPOINTS 1 double\n0 0 0\n"
    warn_empty = "# vtk DataFile Version 3.0\nt\nASCII\nDATASET POLYDATA\nPOINTS 0 double\n"
    good_empty = (
        "# vtk DataFile Version 3.0\nt\nASCII\nDATASET UNSTRUCTURED_GRID\n"
        "POINTS 0 double\nCELLS 0 0\nCELL_TYPES 0\n"
    )
    results = []
    with tempfile.TemporaryDirectory() as d:
        for name, text, should_fail in [
            ("bad_empty.vtk", bad_empty, True),
            ("bad_title.vtk", bad_title, True),
            ("warn_empty.vtk", warn_empty, True),
            ("good_empty.vtk", good_empty, False),
        ]:
            path = os.path.join(d, name)
            with open(path, "w") as f:
                f.write(text)
            problems = check_legacy(path)
            ok = bool(problems) == should_fail
            results.append(ok)
            print(f"{'ok  ' if ok else 'FAIL'} self-test {name}: {problems or 'no problem'}")
    print(f"{sum(results)} passed, {len(results) - sum(results)} failed")
    return 0 if all(results) else 1


def main(argv):
    if argv[1:] == ["--self-test"]:
        return self_test()
    if len(argv) < 2:
        print(__doc__)
        return 2
    return check_tree(argv[1:])


if __name__ == "__main__":
    sys.exit(main(sys.argv))
