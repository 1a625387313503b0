# The body tracker's agent: writes the patient's posture.
agent: body
rules:
  - name: posture
    on: phase(name=$phase)
    match: {nodes: {person: person}}
    after: ["person {posture: $phase}"]
