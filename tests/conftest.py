"""Shared by every test directory: puts tests/ on sys.path for helper modules such as
``firmware_process``."""
