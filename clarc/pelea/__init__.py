"""PELEA: the deliberative agent. It plans with clingo over facts lifted from
the DSR and acts only by editing the DSR (through its own grammar)."""
