# expect: 2 not an HDF5 file
def mutate_bytes(path):
    path.write_text("step,x,y,z\n0,1,2,3\n")
