# The paper's Fig. 11 from a wetdem run, rendered by ParaView: the particles on the screen as
# spheres coloured by the liquid film they carry, the liquid bridges as tubes between their
# partners (particle centre to particle centre, or to the closest point of the wall) whose radius
# grows with their volume, and the screen and its frame.
#
# Usage: xvfb-run -a pvbatch validation/fig11.py RUN_DIR STEP OUT.png
#   RUN_DIR: a native run's directory (its vtk/ and stl/), or a LIGGGHTS run's case directory;
#   STEP: the time step of the vtk/particles_STEP.vtk and vtk/bridges_STEP.vtk files.
# What is drawn is a slab 20 mm thick through the screen's centre, seen from its side, from the
# screen to the frame's top: a cut through the bed that shows the bridges inside it.
import os
import sys

from paraview.simple import (
    CellDatatoPointData, Clip, ColorBy, CreateView, ExtractSurface, GetColorTransferFunction,
    GetScalarBar,
    Glyph, LegacyVTKReader, Render, SaveScreenshot, Show, STLReader, Tube,
)

if len(sys.argv) != 4:
    sys.exit("usage: pvbatch validation/fig11.py RUN_DIR STEP OUT.png")
run, step, out = sys.argv[1], sys.argv[2], sys.argv[3]
files = {
    "particles": os.path.join(run, "vtk", f"particles_{step}.vtk"),
    "bridges": os.path.join(run, "vtk", f"bridges_{step}.vtk"),
    "screen": os.path.join(run, "stl", "screen.stl"),
    "frame": os.path.join(run, "stl", "frame.stl"),
}
for name, path in files.items():
    if not os.path.isfile(path):
        sys.exit(f"fig11.py: no {name} file {path}")

view = CreateView("RenderView")
view.ViewSize = [1400, 900]
view.UseColorPaletteForBackground = 0
view.Background = [1.0, 1.0, 1.0]
view.OrientationAxesVisibility = 0


def clipped(source, origin, normal, whole=False):
    """The part of `source` on the side of the plane that `normal` points away from."""
    clip = Clip(Input=source)
    clip.ClipType = "Plane"
    clip.ClipType.Origin = origin
    clip.ClipType.Normal = normal
    clip.Crinkleclip = int(whole)
    return clip


def slab(source, whole=False, half_width=0.01, bottom=-0.03, top=0.05):
    """What of `source` lies within the slab |y| < half_width, bottom < z < top; `whole` keeps
    every cell that reaches into it (whole spheres, whole bridges)."""
    for origin, normal in (
        ([0, half_width, 0], [0, 1, 0]),
        ([0, -half_width, 0], [0, -1, 0]),
        ([0, 0, top], [0, 0, 1]),
        ([0, 0, bottom], [0, 0, -1]),
    ):
        source = clipped(source, origin, normal, whole)
    return source


for part, colour, opacity in (("screen", [0.45, 0.45, 0.5], 1.0), ("frame", [0.7, 0.7, 0.75], 0.35)):
    shown = Show(slab(STLReader(FileNames=[files[part]]), half_width=0.05), view)
    ColorBy(shown, None)
    shown.AmbientColor = shown.DiffuseColor = colour
    shown.Opacity = opacity

spheres = Glyph(Input=slab(LegacyVTKReader(FileNames=[files["particles"]]), whole=True),
                GlyphType="Sphere")
spheres.GlyphType.Radius = 1.0
spheres.GlyphType.ThetaResolution = spheres.GlyphType.PhiResolution = 24
spheres.ScaleArray = ["POINTS", "radius"]
spheres.ScaleFactor = 1.0
spheres.GlyphMode = "All Points"
shown = Show(spheres, view)
ColorBy(shown, ("POINTS", "liquid"))
film = GetColorTransferFunction("liquid")
film.ApplyPreset("Blues", True)
shown.SetScalarBarVisibility(view, True)
GetScalarBar(film, view).Title = "liquid film on the particle [m3]"

# Tubes need polygonal data and point values: the clipped lines become both.
bridges = CellDatatoPointData(Input=ExtractSurface(
    Input=slab(LegacyVTKReader(FileNames=[files["bridges"]]), whole=True)))
tubes = Tube(Input=bridges)
tubes.Scalars = ["POINTS", "volume"]
tubes.VaryRadius = "By Scalar"
tubes.Radius = 2.0e-4
tubes.RadiusFactor = 4.0
tubes.NumberofSides = 12
shown = Show(tubes, view)
ColorBy(shown, ("POINTS", "volume"))
GetColorTransferFunction("volume").ApplyPreset("Reds", True)
shown.SetScalarBarVisibility(view, True)
GetScalarBar(GetColorTransferFunction("volume"), view).Title = "bridge volume [m3]"
for lut in ("liquid", "volume"):
    bar = GetScalarBar(GetColorTransferFunction(lut), view)
    bar.TitleColor = bar.LabelColor = [0.1, 0.1, 0.1]

view.CameraPosition = [0.02, -0.2, 0.05]
view.CameraFocalPoint = [0.02, 0.0, 0.012]
view.CameraViewUp = [0.0, 0.0, 1.0]
view.CameraViewAngle = 30.0
Render(view)
SaveScreenshot(out, view, ImageResolution=[1400, 900])
print(f"fig11.py: {out}")
