"""Running a CGA session end to end, and what a clinician reads after it."""
