"""Grammars: the YAML rule model, its loader with source positions, guard expressions."""
