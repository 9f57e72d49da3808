"""Fig. 4: g(r) at A = 0.40, 0.50, 0.60 d and the q6 and Z distributions against A, phi = 0.23."""
import figlib

spec, sweep, points = figlib.load()
figlib.save(figlib.structure_figure(spec, sweep, points), spec)
