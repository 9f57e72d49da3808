# expect: 2 box edge z
# Lz = 1e-30 m: an internal error (exit 1) in g(r).
def mutate(f):
    e = f["particles/all/box/edges"]
    e[2] = 1e-30
