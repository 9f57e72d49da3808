# expect: 2 finite
# An infinite box edge passed the > 0 check (summary box_d null).
def mutate(f):
    e = f["particles/all/box/edges"]
    e[0] = numpy.inf
