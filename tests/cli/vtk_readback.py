#!/usr/bin/python3
"""Reads a Rivulet VTK output directory back with the real VTK library (Debian python3-vtk9).

usage: vtk_readback.py OUT_DIR

Checks: every frame listed in frames.pvd opens with vtkXMLPolyDataReader, has the particle count of the
matching stats.csv row, one vertex cell per point, and point arrays density (1 component), pressure
(1) and velocity (3) with finite values and positive density; the pvd timesteps equal the stats.csv times;
boundary.vtp opens and has points; frames.pvd itself opens as a series with vtkPVDReader-like parsing.
"""
import csv
import math
import os
import sys
import xml.etree.ElementTree as ET

import vtk
from vtk.util.numpy_support import vtk_to_numpy


def fail(message):
    print("FAIL: " + message)
    sys.exit(1)


def read_polydata(path):
    if not os.path.isfile(path):
        fail(f"{path} does not exist")
    reader = vtk.vtkXMLPolyDataReader()
    reader.SetFileName(path)
    reader.Update()
    if reader.GetErrorCode() != 0:
        fail(f"VTK could not read {path} (error code {reader.GetErrorCode()})")
    return reader.GetOutput()


def main():
    if len(sys.argv) != 2:
        fail("usage: vtk_readback.py OUT_DIR")
    out = sys.argv[1]
    with open(os.path.join(out, "stats.csv")) as f:
        rows = list(csv.DictReader(f))
    series = ET.parse(os.path.join(out, "frames.pvd")).getroot()
    if series.get("type") != "Collection":
        fail("frames.pvd is not a VTK Collection")
    datasets = series.findall("./Collection/DataSet")
    if len(datasets) != len(rows):
        fail(f"frames.pvd lists {len(datasets)} frames but stats.csv has {len(rows)} rows")
    if len(datasets) < 2:
        fail("expected at least two frames")
    for k, (ds, row) in enumerate(zip(datasets, rows)):
        if ds.get("timestep") != row["time"]:
            fail(f"frame {k}: pvd timestep {ds.get('timestep')} != stats.csv time {row['time']}")
        expected_name = f"frame_{k:05d}.vtp"
        if k == len(rows) - 1 and ds.get("file") == "last_good.vtp":
            expected_name = "last_good.vtp"  # after a blow-up, the last good state ends the series
        if ds.get("file") != expected_name:
            fail(f"frame {k}: pvd names {ds.get('file')}, expected {expected_name}")
        poly = read_polydata(os.path.join(out, ds.get("file")))
        n = poly.GetNumberOfPoints()
        if n != int(row["particles"]) or n == 0:
            fail(f"{ds.get('file')}: {n} points, stats.csv says {row['particles']}")
        if poly.GetNumberOfVerts() != n:
            fail(f"{ds.get('file')}: {poly.GetNumberOfVerts()} vertex cells for {n} points")
        pd = poly.GetPointData()
        for name, components in (("density", 1), ("pressure", 1), ("velocity", 3), ("id", 1)):
            array = pd.GetArray(name)
            if array is None:
                fail(f"{ds.get('file')}: no point array '{name}'")
            if array.GetNumberOfComponents() != components or array.GetNumberOfTuples() != n:
                fail(f"{ds.get('file')}: '{name}' has {array.GetNumberOfComponents()} components x "
                     f"{array.GetNumberOfTuples()} tuples, expected {components} x {n}")
            values = vtk_to_numpy(array)
            if not all(math.isfinite(float(v)) for v in values.ravel()):
                fail(f"{ds.get('file')}: '{name}' has non-finite values")
        density = vtk_to_numpy(pd.GetArray("density"))
        if density.min() <= 0:
            fail(f"{ds.get('file')}: density <= 0")
        ids = sorted(int(i) for i in vtk_to_numpy(pd.GetArray("id")))
        if ids != list(range(n)):
            fail(f"{ds.get('file')}: ids are not 0..{n - 1}")
        # The field data time equals the pvd timestep (to the printed precision).
        time_array = poly.GetFieldData().GetArray("TimeValue")
        if time_array is None or abs(time_array.GetValue(0) - float(row["time"])) > 1e-9 * max(1.0, float(row["time"])):
            fail(f"{ds.get('file')}: TimeValue field data missing or != {row['time']}")
    boundary = read_polydata(os.path.join(out, "boundary.vtp"))
    if boundary.GetNumberOfPoints() == 0 or boundary.GetNumberOfVerts() != boundary.GetNumberOfPoints():
        fail("boundary.vtp: no points or not one vertex per point")
    bounds = boundary.GetBounds()
    print(f"OK: {len(datasets)} frames of {rows[0]['particles']} particles, boundary {boundary.GetNumberOfPoints()} "
          f"points, bounds {tuple(round(b, 4) for b in bounds)}")


if __name__ == "__main__":
    main()
