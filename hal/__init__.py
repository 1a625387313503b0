"""Hardware abstraction layer: device interfaces and backends. Knows nothing of the DSR."""
