# expect: 2 same position
# args: --frames -1:
# A frame written as zeros: every particle at the origin (a neighbour search without end).
def mutate(f):
    v = f["particles/all/position/value"]
    v[-1] = 0.0
