# The HMC agent (human motion capture): the phases of a Get Up & Go test,
# from the body tracker, as the patient's posture.
agent: hmc
rules:
  - name: body_phase
    on: phase(name=$phase)
    match: {nodes: {person: person}}
    after: ["person {posture: $phase}"]
