"""The machine a run uses: numba threads, the compile cache, throughput records and the machine
record.
"""
