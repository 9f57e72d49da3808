# expect: 2 finite
def mutate(f):
    e = f["particles/all/box/edges"]
    e[1] = numpy.nan
