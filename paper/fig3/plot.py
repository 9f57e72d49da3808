"""Fig. 3: g(r) at A = 0.36, 0.40, 0.50 d and the q6 and Z distributions against A, phi = 0.20."""
import figlib

spec, sweep, points = figlib.load()
figlib.save(figlib.structure_figure(spec, sweep, points), spec)
