"""The case file: its schema (pydantic models), reading and writing it, the limits of what it may
ask, and starting templates.
"""
