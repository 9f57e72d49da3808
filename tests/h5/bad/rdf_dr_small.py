# expect: 2 --rdf-dr
# args: --rdf-dr 1e-9
def mutate(f):
    pass
