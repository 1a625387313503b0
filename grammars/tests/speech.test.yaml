grammar: ../speech.yaml
cases:
  - name: says the question, then waits for the answer
    given: snapshots/item.yaml
    expect:
      fires: [start_speaking, await_answer, listen]
      actions: [{say: {text: "Do you need help to eat?"}}, listen]
      during: ["robot -is-> speaking", "!robot -is_not-> speaking"]
      after: ["robot -finish-> speaking", "part {spoken: 'Do you need help to eat?'}",
              "person -waiting-> answer"]
  - name: the same sentence is not said twice
    given: snapshots/said.yaml
    expect: {fires: [await_answer, listen], not_fires: [start_speaking, new_sentence]}
  - name: a voice answer ends the wait
    given: snapshots/waiting.yaml
    events: ["answer(value=3)"]
    expect:
      fires: [listen, got_answer]
      after: ["person -got-> answer {value: 3, by: voice}", "!person -waiting-> answer"]
  - name: eight seconds of silence
    given: snapshots/waiting.yaml
    advance: 8s
    expect: {fires: [listen, no_answer], after: ["person -none-> answer"]}
  - name: seven seconds are not yet silence
    given: snapshots/waiting.yaml
    advance: 7s
    expect: {fires: [listen], after: ["person -waiting-> answer"]}
  - name: an answer before the timeout withdraws it
    given: snapshots/waiting.yaml
    events: ["answer(value=1)"]
    advance: 20s
    expect: {fires: [listen, got_answer], not_fires: [no_answer]}
  - name: asking for help keeps the wait and says so
    given: snapshots/waiting.yaml
    events: ["command(name=help)"]
    expect:
      fires: [listen, asks_for_help]
      after: ["person -waiting-> answer", "person -wants-> help {what: help}"]
  - name: a failed utterance is not taken as said, nor retried by itself
    given: snapshots/item.yaml
    fail: [say]
    expect:
      fires: [start_speaking]
      after: ["robot -finish-> speaking", "part {failed: 'Do you need help to eat?'}",
              "!person -waiting-> answer"]
  - name: nothing is said without a patient to wait for
    given:
      dsr: 1
      nodes:
        robot: {type: robot}
        person: {type: person}
        speaking: {type: status}
        answer: {type: status}
        test: {type: test}
        part: {type: test_part, attrs: {kind: question}}
      edges: ["robot -is_not-> speaking", "test -is_in-> part {text: 'Hello'}"]
    expect: {fires: [start_speaking], not_fires: [await_answer]}
  - name: a new sentence is said in turn
    given: snapshots/next_question.yaml
    expect:
      fires: [new_sentence, start_speaking, await_answer, listen]
      actions: [{say: {text: "Can you bathe alone?"}}, listen]
      after: ["person -waiting-> answer"]
  - name: listens while it waits
    given: snapshots/said.yaml
    expect:
      fires: [await_answer, listen]
      actions: [{listen: {options: ["Unable", "Needs help cutting, spreading butter", "Independent"]}}]
  - name: words that are no option are noted, and the wait goes on
    given: snapshots/waiting.yaml
    events: ["unrecognised(text='banana')"]
    expect:
      fires: [listen, misheard]
      after: ["person -waiting-> answer", "answer {text: 'banana'}"]
