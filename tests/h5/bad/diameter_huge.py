# expect: 2 --diameter
# args: --diameter 1e300
# --diameter 1e300: the box shrinks below a particle; was exit 1.
def mutate(f):
    pass
