# expect: 2 never written
# args: --frames -1:
# The position series extended by one frame that was never written: read as zeros, it was
# analysed as "RCP-gas, dense 1.000, mean Z 2826".
def mutate(f):
    p = f["particles/all/position"]
    n = p["value"].shape[0]
    for name in ("value", "step", "time"):
        p[name].resize(n + 1, axis=0)
    p["step"][n] = p["step"][n - 1] + 100
    p["time"][n] = p["time"][n - 1] + 1e-4
