# expect: 2 never written
# A declared-huge position dataset [4][1e6][3] with nothing written: analyze hung.
def mutate(f):
    p = f["particles/all/position"]
    del p["value"], p["step"], p["time"]
    p.create_dataset("value", shape=(4, 1000000, 3), dtype="f8", chunks=(1, 1000, 3))
    p["step"] = numpy.arange(4, dtype="i8") * 100
    p["time"] = numpy.arange(4, dtype="f8") * 1e-4
