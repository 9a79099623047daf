"""What a run writes: the writers the loop calls (snapshots, series, summary), atomic files and path
checks.
"""
