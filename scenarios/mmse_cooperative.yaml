# The cognitive screening: open questions (the day, the month, the city)
# checked against the session's clock and place; the patient gets them right.
scenario: mmse-cooperative
protocol: mmse
patient: {id: P012, name: Teresa}
default: {answer: best, by: voice, after: 3s}
expect:
  status: done
  skipped: 0
