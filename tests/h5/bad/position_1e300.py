# expect: 2 box lengths
# args: --frames -1:
# A position of 1e300 wrapped to garbage and the frame was labelled liquid.
def mutate(f):
    v = f["particles/all/position/value"]
    v[-1, 0, 0] = 1e300
