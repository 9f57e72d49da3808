# expect: 2 damaged
# Random bytes over the file's metadata (after the superblock): was "no particle group" or
# "no /parameters/derived attribute diameter", which sent the user looking for a missing group.
def mutate_bytes(path):
    data = bytearray(path.read_bytes())
    rng = random.Random(19)
    for k in range(48, 4096):
        data[k] = rng.randrange(256)
    path.write_bytes(bytes(data))
