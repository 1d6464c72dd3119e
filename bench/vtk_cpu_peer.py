# Copied from the project's shared bench folder (bench/vtk_cpu_peer.py of the issue-16 brief,
# 2026-12-16), unchanged but for this header; run by bench/vtk_peer.sh.
# Peer timing: VTK 9 CPU ray caster (vtkFixedPointVolumeRayCastMapper) on a u8 NIfTI volume such as
# data/bonsai.nii.gz, with the bonsai database's default transfer function, shading, 0.5-voxel steps.
# usage: xvfb-run -a /usr/bin/python3 vtk_cpu_peer.py VOLUME.nii.gz WIDTH HEIGHT FRAMES OUT.png
# prints: vtk_first_s (first frame) median_s min_s (of FRAMES frames, camera turning 0.5 deg each)
# Note: under Xvfb this mapper's image looked blocky at silhouettes (4-voxel steps) in our runs; compare
# images as well as times, and say so if its quality is not comparable.
import sys, time, statistics
import numpy as np, nibabel as nib, vtk
from vtk.util import numpy_support
path, W, H, N, out = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4]), sys.argv[5]
a = np.asarray(nib.load(path).dataobj).astype(np.uint8)          # x, y, z
img = vtk.vtkImageData(); img.SetDimensions(*a.shape)
img.GetPointData().SetScalars(numpy_support.numpy_to_vtk(a.transpose(2, 1, 0).ravel(), deep=True, array_type=vtk.VTK_UNSIGNED_CHAR))
# the same transfer function as svx's database default for bonsai (points value -> colour, extinction/unit)
ctf = vtk.vtkColorTransferFunction(); otf = vtk.vtkPiecewiseFunction()
for v, c, tau in ((0.0, (0, 0, 0), 0.0), (88.5, (0.9, 0.5, 0.2), 0.05), (177.0, (1.0, 1.0, 0.9), 0.5)):
    ctf.AddRGBPoint(v, *c); otf.AddPoint(v, 1.0 - np.exp(-tau))
prop = vtk.vtkVolumeProperty(); prop.SetColor(ctf); prop.SetScalarOpacity(otf); prop.SetInterpolationTypeToLinear(); prop.ShadeOn()
m = vtk.vtkFixedPointVolumeRayCastMapper(); m.SetInputData(img); m.SetNumberOfThreads(2)
m.SetAutoAdjustSampleDistances(0); m.SetSampleDistance(0.5)
m.SetImageSampleDistance(1.0); m.SetMinimumImageSampleDistance(1.0); m.SetMaximumImageSampleDistance(1.0)
m.SetLockSampleDistanceToInputSpacing(0)
vol = vtk.vtkVolume(); vol.SetMapper(m); vol.SetProperty(prop)
ren = vtk.vtkRenderer(); ren.AddVolume(vol)
cam = ren.GetActiveCamera(); cam.SetPosition(620, -380, 420); cam.SetFocalPoint(128, 128, 128); cam.SetViewUp(0, 0, 1); cam.SetViewAngle(30)
rw = vtk.vtkRenderWindow(); rw.SetOffScreenRendering(1); rw.AddRenderer(ren); rw.SetSize(W, H)
t0 = time.perf_counter(); rw.Render(); first = time.perf_counter() - t0
ts = []
for i in range(N):
    cam.Azimuth(0.5); t0 = time.perf_counter(); rw.Render(); ts.append(time.perf_counter() - t0)
w2i = vtk.vtkWindowToImageFilter(); w2i.SetInput(rw); w2i.Update()
pw = vtk.vtkPNGWriter(); pw.SetFileName(out); pw.SetInputConnection(w2i.GetOutputPort()); pw.Write()
print("vtk_first_s %.4f median_s %.4f min_s %.4f" % (first, statistics.median(ts), min(ts)))
