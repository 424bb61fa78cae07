"""Reads a .vti written by lbmcore with VTK's vtkXMLImageDataReader and compares it with probe values."""
import sys

import vtk


def main(vti_path, probe_path):
    reader = vtk.vtkXMLImageDataReader()
    reader.SetFileName(vti_path)
    reader.Update()
    image = reader.GetOutput()
    with open(probe_path) as f:
        nx, ny = (int(v) for v in f.readline().split())
        probes = [line.split() for line in f if line.strip()]
    dims = image.GetDimensions()
    if dims != (nx, ny, 1):
        sys.exit(f"dimensions {dims}, expected {(nx, ny, 1)}")
    data = image.GetPointData()
    for name, ncomp in (("density", 1), ("pressure", 1), ("velocity", 3), ("vorticity", 1), ("solid", 1)):
        array = data.GetArray(name)
        if array is None:
            sys.exit(f"array {name} missing")
        if array.GetNumberOfComponents() != ncomp or array.GetNumberOfTuples() != nx * ny:
            sys.exit(f"array {name}: {array.GetNumberOfComponents()} components, {array.GetNumberOfTuples()} tuples")
    for p in probes:
        k = int(p[0])
        rho, ux, uy, w, solid = (float(v) for v in p[1:])
        got = (data.GetArray("density").GetValue(k), data.GetArray("velocity").GetComponent(k, 0),
               data.GetArray("velocity").GetComponent(k, 1), data.GetArray("vorticity").GetValue(k),
               data.GetArray("solid").GetValue(k))
        for g, e, name in zip(got, (rho, ux, uy, w, solid), ("density", "ux", "uy", "vorticity", "solid")):
            if g != e:
                sys.exit(f"point {k} {name}: VTK read {g!r}, expected {e!r}")
    # Point k = i + nx j sits at the cell centre (i + 1/2, j + 1/2).
    x = image.GetPoint(nx + 1)
    if abs(x[0] - 1.5) > 1e-12 or abs(x[1] - 1.5) > 1e-12:
        sys.exit(f"point (1, 1) at {x}, expected (1.5, 1.5)")
    print(f"VTK {vtk.vtkVersion.GetVTKVersion()} read {vti_path}: {nx} x {ny}, 5 arrays, {len(probes)} probes match")


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
