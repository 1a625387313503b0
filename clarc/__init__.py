"""CLARC: a production system for cognitive robots."""
__version__ = "0.1.0"
