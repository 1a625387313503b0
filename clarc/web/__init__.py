"""The clinician's console: a web application over the CGAmed store and the session engine."""
