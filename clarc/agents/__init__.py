"""Agents: the runtime (Algorithm 1 of CORTEX) and the CLARC agents' action handlers."""
