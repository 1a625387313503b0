# The HMC agent (human motion capture): the phases of a Get Up & Go test,
# from the body tracker, as the patient's posture.
agent: hmc
rules:
  - name: body_phase
    on: phase(name=$phase)
    match: {nodes: {person: person}}
    after: ["person {posture: $phase}"]

  - name: command_watched
    description: "the three-stage command: the stages the tracker saw the hands do are the answer"
    on: command_seen(stages=$stages)
    match: {nodes: {person: person, answer: {type: status, name: answer}}}
    before: ["person -waiting-> answer"]  # noqa: C401 (answers: voice, touch, tablet, body)
    after: ["person -got-> answer {value: $stages, by: 'body'}"]  # noqa: C401
