# expect: 2 boundary
# Two "none" directions: an internal error (exit 1) in the slab g(r).
def mutate(f):
    b = f["particles/all/box"]
    b.attrs["boundary"] = numpy.array([b"periodic", b"none", b"none"], dtype="S8")
