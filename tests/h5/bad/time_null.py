# expect: 2 null dataspace
# position/time with a null dataspace: was a segfault.
def mutate(f):
    p = f["particles/all/position"]
    del p["time"]
    p["time"] = h5py.Empty("f8")
