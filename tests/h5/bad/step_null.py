# expect: 2 null dataspace
# A trajectory whose position/step has an HDF5 null dataspace (no values): was a segfault.
def mutate(f):
    p = f["particles/all/position"]
    del p["step"]
    p["step"] = h5py.Empty("i8")
