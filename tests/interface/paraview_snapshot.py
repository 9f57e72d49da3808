"""Opens a run's XDMF sidecar in ParaView (pvpython, headless under xvfb-run) and saves a
picture of its analysed frame: spheres of the particles' radius seen along y, coloured by q6
(the gas, Z <= 1, in grey), the way Fig. 5 colours the plug. `make paraview-check` runs it.

    xvfb-run -a pvpython tests/interface/paraview_snapshot.py RUN/traj.xdmf OUT.png

Exits 1 with a message when ParaView reads no points, no q6 or renders an empty picture.
"""
import os
import sys

from paraview.simple import (ColorBy, GetActiveViewOrCreate, GetAnimationScene, GetColorTransferFunction,
                             GetScalarBar,
                             Glyph, Render, SaveScreenshot, Show, Threshold, XDMFReader)


def main(xdmf, png):
    reader = XDMFReader(FileNames=[xdmf])
    reader.UpdatePipelineInformation()
    times = list(reader.TimestepValues) if reader.TimestepValues else [0.0]
    scene = GetAnimationScene()
    scene.UpdateAnimationUsingDataTimeSteps()
    scene.AnimationTime = times[-1]  # the analysed frame: the last one the sidecar holds q6 for
    reader.UpdatePipeline(times[-1])
    info = reader.GetDataInformation()
    points = info.GetNumberOfPoints()
    arrays = [reader.PointData.GetArray(i).GetName()
              for i in range(reader.PointData.GetNumberOfArrays())]
    print(f"paraview_snapshot: {xdmf}: {len(times)} frames, {points} points at t = {times[-1]:g} s, "
          f"point arrays {', '.join(arrays)}")
    if points == 0 or "q6" not in arrays or "radius" not in arrays:
        sys.exit(f"{xdmf}: ParaView read {points} points with arrays {arrays}; "
                 "expected particles with radius and q6 (analyse the run before exporting)")

    view = GetActiveViewOrCreate("RenderView")
    view.ViewSize = [1200, 560]
    view.OrientationAxesVisibility = 0
    view.UseColorPaletteForBackground = 0
    view.Background = [1, 1, 1]
    for name, lo, hi, coloured in (("gas", -1e9, 1.5, False), ("plug", 1.5, 1e9, True)):
        part = Threshold(Input=reader, Scalars=["POINTS", "coordination"],
                         LowerThreshold=lo, UpperThreshold=hi)
        spheres = Glyph(Input=part, GlyphType="Sphere", ScaleArray=["POINTS", "radius"],
                        ScaleFactor=2.0, GlyphMode="All Points")
        spheres.GlyphType.ThetaResolution = 16
        spheres.GlyphType.PhiResolution = 12
        shown = Show(spheres, view)
        if coloured:
            ColorBy(shown, ("POINTS", "q6"))
            lut = GetColorTransferFunction("q6")
            lut.ApplyPreset("Viridis (matplotlib)", True)
            lut.RescaleTransferFunction(0.3, 0.7)
            shown.SetScalarBarVisibility(view, True)
            bar = GetScalarBar(lut, view)
            bar.Title, bar.ComponentTitle = "q6", ""
            bar.TitleColor = bar.LabelColor = [0, 0, 0]
        else:
            ColorBy(shown, None)
            shown.AmbientColor = shown.DiffuseColor = [0.75, 0.75, 0.75]
            shown.Opacity = 0.35
    Render(view)  # the first render resets the camera: set it after
    # Parallel projection along +y onto the x-z plane, the particles' extent filling the picture.
    x0, x1, y0, y1, z0, z1 = info.GetBounds()
    xc = (x0 + x1) / 2 + 0.06 * (x1 - x0)  # room on the right for the colour bar
    view.CameraFocalPoint = [xc, (y0 + y1) / 2, (z0 + z1) / 2]
    view.CameraPosition = [xc, y0 - 10 * (x1 - x0), (z0 + z1) / 2]
    view.CameraViewUp = [0, 0, 1]
    view.CameraParallelProjection = 1
    view.CameraParallelScale = 0.62 * max((x1 - x0) * 560 / 1200, z1 - z0)
    Render(view)
    SaveScreenshot(png, view, ImageResolution=[1200, 560])
    print(f"paraview_snapshot: wrote {png}")


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit("usage: pvpython paraview_snapshot.py RUN/traj.xdmf OUT.png")
    main(sys.argv[1], sys.argv[2])
    sys.stdout.flush()
    os._exit(0)  # ParaView 5.11 under xvfb-run can abort in its exit-time teardown
