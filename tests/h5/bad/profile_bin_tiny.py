# expect: 2 --profile-bin
# args: --profile-bin 1e-300
# An x-profile bin of 1e-300 d silently became one bin.
def mutate(f):
    pass
