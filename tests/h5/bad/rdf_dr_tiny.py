# expect: 2 --rdf-dr
# args: --rdf-dr 1e-300
# A g(r) bin of 1e-300 d: bad_alloc, exit 1.
def mutate(f):
    pass
