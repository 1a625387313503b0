"""Rule tests: ``*.test.yaml`` files run against snapshot graphs (``clarc test``)."""
