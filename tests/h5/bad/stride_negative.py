# expect: 2 --stride
# args: --stride -1
# --stride -1 wrapped to 2^64 - 1.
def mutate(f):
    pass
