"""What is measured while a run goes: wave gauges, pressure probes and the overtopping line, sampled
at exact times.
"""
