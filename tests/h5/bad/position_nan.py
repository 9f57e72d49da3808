# expect: 2 particle 3
# args: --frames -1:
def mutate(f):
    v = f["particles/all/position/value"]
    v[-1, 3, 1] = numpy.nan
