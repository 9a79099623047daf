"""What is computed after a run: wave statistics, spectra, reflection split, overtopping windows,
reanalysis and report plots.
"""
