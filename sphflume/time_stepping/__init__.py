"""time_stepping"""
