"""Reads every frame of a distributed run's frames.pvd with vtkXMLPPolyDataReader and checks it against the
single-process run's frame: the same number of points, the same arrays, every particle id once.
Usage: read_pvtp.py RANKS_DIR SINGLE_DIR"""
import os
import re
import sys

import numpy as np
import vtk
from vtk.util.numpy_support import vtk_to_numpy

ranks_dir, single_dir = sys.argv[1], sys.argv[2]
frames = re.findall(r'file="([^"]+)"', open(os.path.join(ranks_dir, "frames.pvd")).read())
assert frames and all(f.endswith(".pvtp") for f in frames), frames
for name in frames:
    reader = vtk.vtkXMLPPolyDataReader()
    reader.SetFileName(os.path.join(ranks_dir, name))
    reader.Update()
    whole = reader.GetOutput()
    single = vtk.vtkXMLPolyDataReader()
    single.SetFileName(os.path.join(single_dir, name.replace(".pvtp", ".vtp")))
    single.Update()
    ref = single.GetOutput()
    assert whole.GetNumberOfPoints() == ref.GetNumberOfPoints() > 0, (name, whole.GetNumberOfPoints(), ref.GetNumberOfPoints())
    data, ref_data = whole.GetPointData(), ref.GetPointData()
    arrays = sorted(data.GetArrayName(k) for k in range(data.GetNumberOfArrays()))
    ref_arrays = sorted(ref_data.GetArrayName(k) for k in range(ref_data.GetNumberOfArrays()))
    assert arrays == ref_arrays == ["density", "id", "pressure", "velocity"], (arrays, ref_arrays)
    for a in arrays:
        assert data.GetArray(a).GetNumberOfTuples() == whole.GetNumberOfPoints(), a
    ids = np.sort(vtk_to_numpy(data.GetArray("id")))
    assert np.array_equal(ids, np.arange(whole.GetNumberOfPoints())), "ids are not each particle once"
    print(f"{name}: {whole.GetNumberOfPoints()} points, arrays {arrays}")
