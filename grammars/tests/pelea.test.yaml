# PELEA's HighToLow (grammars/pelea.yaml): each plan action delivered as
# plan(action=..., item=...) and the DSR edits it makes; the *_said rules that
# turn "the robot has said it" into the planning model's flags.
# Snapshots: snapshots/pelea_*.yaml, the shape of clarc/session/world.py with
# the first two Barthel items (feeding, bathing) in English.
grammar: ../pelea.yaml
cases:
  # ------------------------------------------------ the test's sentences --
  - name: greet writes the greeting for Speech to say
    given: snapshots/pelea_start.yaml
    events: ["plan(action='greet', item='')"]
    expect:
      fires: [greet]
      actions: []
      after:
        - "test -is_in-> part {text: 'Hello Carlos, I am the assistant robot. Nice to meet you.', kind: greet, item: '', options: []}"
        - "part {spoken: '', failed: '', kind: greet, item: ''}"
        - "test {greeted: false}"
  - name: greeting again resets what was said and is not flagged twice
    given: snapshots/pelea_greeting_said.yaml
    events: ["plan(action='greet', item='')"]
    expect:
      fires: [greeting_said, greet]
      after:
        - "test -is_in-> part {text: 'Hello Carlos, I am the assistant robot. Nice to meet you.', kind: greet}"
        - "part {spoken: '', failed: '', kind: greet}"
        - "test {greeted: true}"
  - name: another action's event does not greet
    given: snapshots/pelea_start.yaml
    events: ["plan(action='introduce', item='')"]
    expect:
      fires: [introduce]
      not_fires: [greet]
      after: ["test -is_in-> part {kind: introduce}"]
  - name: the greeting being said is not yet a greeting said
    given: snapshots/pelea_greeting.yaml
    expect:
      fires: []
      after: ["test {greeted: false}", "robot -is-> speaking"]
  - name: the greeting said sets test.greeted
    given: snapshots/pelea_greeting_said.yaml
    expect:
      fires: [greeting_said]
      after: ["test {greeted: true}", "test {introduced: false}"]

  - name: introduce writes the introduction; it is not said yet
    given: snapshots/pelea_greeting_said.yaml
    events: ["plan(action='introduce', item='')"]
    expect:
      fires: [greeting_said, introduce]
      not_fires: [introduction_said]
      after:
        - "test -is_in-> part {text: 'I am going to ask you some questions about your daily activities. For each question I will read some answers. You can say the number of your answer, or touch it on the screen.', kind: introduce, item: '', options: []}"
        - "part {spoken: '', failed: '', kind: introduce, item: ''}"
        - "robot -finish-> speaking"
        - "test {greeted: true, introduced: false}"
  - name: the introduction said sets test.introduced
    given: snapshots/pelea_intro_said.yaml
    expect:
      fires: [introduction_said]
      not_fires: [greeting_said]
      after: ["test {introduced: true}"]

  - name: goodbye writes the farewell; it is not said yet
    given: snapshots/pelea_asked.yaml
    events: ["plan(action='goodbye', item='')"]
    expect:
      fires: [goodbye]
      not_fires: [goodbye_said]
      after:
        - "test -is_in-> part {text: 'Thank you, Carlos. We have finished. Goodbye!', kind: goodbye, item: '', options: []}"
        - "part {spoken: '', failed: '', kind: goodbye, item: ''}"
        - "robot -finish-> speaking"
        - "test {goodbye: false}"
  - name: the farewell said sets test.goodbye
    given: snapshots/pelea_goodbye_said.yaml
    expect:
      fires: [goodbye_said]
      after: ["test {goodbye: true}"]

  - name: call_back calls the patient back and stops waiting
    given: snapshots/pelea_lost.yaml
    events: ["plan(action='call_back', item='')"]
    expect:
      fires: [call_back]
      after:
        - "test -is_in-> part {text: 'Carlos, please come back in front of me.', kind: call_back, item: '', options: []}"
        - "part {spoken: '', failed: '', kind: call_back, item: ''}"
        - "!person -waiting-> answer"
        - "test -current-> feeding"
        - "feeding {status: asking, tries: 1}"

  # -------------------------------------------------------- the items ----
  - name: ask writes the item's prompt and options and makes it current
    given: snapshots/pelea_start.yaml
    events: ["plan(action='ask', item='feeding')"]
    expect:
      fires: [{ask: {item: feeding}}]
      after:
        - "test -is_in-> part {text: 'Do you need help to eat? The answers are: one: I cannot eat on my own, two: I need help to cut food or spread butter, or soft food, three: I eat on my own.', kind: question, item: feeding, options: ['I cannot eat on my own', 'I need help to cut food or spread butter, or soft food', 'I eat on my own']}"
        - "part {spoken: '', failed: '', kind: question, item: feeding}"
        - "test -current-> feeding"
        - "feeding {tries: 1, status: asking}"
        - "!test -current-> bathing"
        - "bathing {tries: 0, status: pending}"
  - name: ask of the next item once the answer is recorded
    given: snapshots/pelea_answered.yaml
    events: ["plan(action='record_answer', item='feeding')", "plan(action='ask', item='bathing')"]
    expect:
      fires: [{record_answer: {item: feeding}}, {ask: {item: bathing}}]
      after:
        - "feeding {status: answered, score: 5}"
        - "!test -current-> feeding"
        - "test -is_in-> part {text: 'Can you take a bath or a shower on your own? The answers are: one: I need help to bathe, two: I bathe or shower alone.', kind: question, item: bathing, options: ['I need help to bathe', 'I bathe or shower alone']}"
        - "part {spoken: '', kind: question, item: bathing}"
        - "test -current-> bathing"
        - "bathing {tries: 1, status: asking}"
  - name: ask of an item the test does not have does nothing
    given: snapshots/pelea_start.yaml
    events: ["plan(action='ask', item='grooming')"]
    expect:
      fires: []
      after:
        - "test -is_in-> part {text: '', kind: idle}"
        - "!test -current-> feeding"
        - "!test -current-> bathing"

  - name: record_answer keeps the option, its score and how it was given
    given: snapshots/pelea_answered.yaml
    events: ["plan(action='record_answer', item='feeding')"]
    expect:
      fires: [{record_answer: {item: feeding, option: feeding_2, value: 2, by: touch}}]
      after:
        - "feeding {status: answered, option: 2, score: 5, by: touch}"
        - "test -is_in-> part {text: '', kind: idle, item: '', options: []}"
        - "part {kind: idle, item: ''}"
        - "!test -current-> feeding"
        - "!person -got-> answer"
  - name: a value that is none of the item's options is taken as not understood
    given: snapshots/pelea_bad_answer.yaml
    events: ["plan(action='record_answer', item='feeding')"]
    expect:
      fires: [answer_not_an_option]
      not_fires: [record_answer]
      after:
        - "feeding {status: asking, tries: 1}"
        - "person -none-> answer"
        - "!person -got-> answer"
        - "test -current-> feeding"
  - name: a real option is recorded, not taken as not understood
    given: snapshots/pelea_answered.yaml
    events: ["plan(action='record_answer', item='feeding')"]
    expect:
      fires: [record_answer]
      not_fires: [answer_not_an_option]
  - name: record_answer for an item not being asked does nothing
    given: snapshots/pelea_answered.yaml
    events: ["plan(action='record_answer', item='bathing')"]
    expect:
      fires: []
      after: ["feeding {status: asking}", "bathing {status: pending}", "person -got-> answer {value: 2}"]

  - name: repeat_options after a silence reads the options out (try 2)
    given: snapshots/pelea_silence.yaml
    events: ["plan(action='repeat_options', item='feeding')"]
    expect:
      fires: [repeat_options]
      after:
        - "test -is_in-> part {text: 'The answers are: one: I cannot eat on my own, two: I need help to cut food or spread butter, or soft food, three: I eat on my own.', kind: question, item: feeding, options: ['I cannot eat on my own', 'I need help to cut food or spread butter, or soft food', 'I eat on my own']}"
        - "part {spoken: '', failed: '', kind: question, item: feeding}"
        - "feeding {tries: 2, status: asking}"
        - "!person -none-> answer"
        - "test -current-> feeding"
  - name: repeat_options needs a silence
    given: snapshots/pelea_asked.yaml
    events: ["plan(action='repeat_options', item='feeding')"]
    expect: {fires: [], after: ["feeding {tries: 1}", "person -waiting-> answer"]}

  - name: skip_item after the second silence leaves the item without a score
    given: snapshots/pelea_second_silence.yaml
    events: ["plan(action='skip_item', item='feeding')"]
    expect:
      fires: [skip_item]
      after:
        - "feeding {status: skipped, option: null, score: null, by: null, tries: 2}"
        - "test -is_in-> part {text: '', kind: idle, item: '', options: []}"
        - "part {kind: idle, item: ''}"
        - "!test -current-> feeding"
        - "!person -none-> answer"

  - name: describe_options answers a help request with the item's explanation
    given: snapshots/pelea_help.yaml
    events: ["plan(action='describe_options', item='feeding')"]
    expect:
      fires: [describe_options]
      after:
        - "test -is_in-> part {text: 'Let me explain. Do you need help to eat? Choose the answer closest to what you do on a normal day. The answers are: one: I cannot eat on my own, two: I need help to cut food or spread butter, or soft food, three: I eat on my own. Say the number, or touch the answer on the screen.', kind: question, item: feeding, options: ['I cannot eat on my own', 'I need help to cut food or spread butter, or soft food', 'I eat on my own']}"
        - "part {spoken: '', failed: '', kind: question, item: feeding}"
        - "!person -wants-> help"
        - "!person -waiting-> answer"
        - "feeding {tries: 1, helped: true}"
        - "test -current-> feeding"
  - name: describe_options needs a help request
    given: snapshots/pelea_asked.yaml
    events: ["plan(action='describe_options', item='feeding')"]
    expect: {fires: [], after: ["person -waiting-> answer"]}

  - name: repeat_question asks again without counting a try
    given: snapshots/pelea_asked.yaml
    events: ["plan(action='repeat_question', item='feeding')"]
    expect:
      fires: [repeat_question]
      after:
        - "test -is_in-> part {text: 'Do you need help to eat? The answers are: one: I cannot eat on my own, two: I need help to cut food or spread butter, or soft food, three: I eat on my own.', kind: question, item: feeding}"
        - "part {spoken: '', failed: '', kind: question, item: feeding}"
        - "!person -waiting-> answer"
        - "feeding {tries: 1, status: asking}"
        - "test -current-> feeding"

  # ----------------------------------------------- the clinician, results --
  - name: call_clinician calls the clinician
    given: snapshots/pelea_second_silence.yaml
    events: ["plan(action='call_clinician', item='')"]
    expect:
      fires: [call_clinician]
      actions: [{call: {reason: 'two unanswered items'}}]
      after: ["robot -calls-> clinician {reason: 'two unanswered items'}"]

  # Actions in a rule test complete at once with no result (the format has no
  # way to give one), so $total and $message come back null.
  - name: store_results stores the test, then flags it stored
    given: snapshots/pelea_goodbye_said.yaml
    events: ["plan(action='store_results', item='')"]
    expect:
      fires: [goodbye_said, store_results]
      actions: [{store: {test: test}}]
      during: ["test {stored: false, goodbye: true}"]
      after: ["test {stored: true, total: null}"]
  - name: a failed store does not flag the test stored
    given: snapshots/pelea_goodbye_said.yaml
    events: ["plan(action='store_results', item='')"]
    fail: [store]
    expect:
      fires: [goodbye_said, store_results]
      actions: [store]
      after: ["test {stored: false}"]

  - name: notify_clinician tells the clinician the results wait
    given: snapshots/pelea_goodbye_said.yaml
    events: ["plan(action='notify_clinician', item='')"]
    expect:
      fires: [goodbye_said, notify_clinician]
      actions: [{notify: {test: test}}]
      during: ["!robot -notified-> clinician", "test {notified: false}"]
      after: ["robot -notified-> clinician", "test {notified: true}"]
  - name: a failed notification notifies nobody
    given: snapshots/pelea_goodbye_said.yaml
    events: ["plan(action='notify_clinician', item='')"]
    fail: [notify]
    expect:
      fires: [goodbye_said, notify_clinician]
      after: ["!robot -notified-> clinician", "test {notified: false}"]

  # ------------------------------------- the timed test (Get Up & Go) ----
  - name: instruct writes the walking test's instructions
    given: snapshots/pelea_gug_introduced.yaml
    events: ["plan(action='instruct', item='')"]
    expect:
      fires: [instruct]
      not_fires: [instructions_said]
      after:
        - "test -is_in-> part {kind: instruct, item: '', options: []}"
        - "part {spoken: '', failed: '', kind: instruct}"
        - "test {instructed: false}"
  - name: the instructions said set test.instructed
    given: snapshots/pelea_gug_instructed.yaml
    expect:
      fires: [instructions_said]
      after: ["test {instructed: true, walking: false}"]
  - name: start_walk says go
    given: snapshots/pelea_gug_instructed.yaml
    events: ["plan(action='start_walk', item='')"]
    expect:
      fires: [instructions_said, start_walk]
      not_fires: [go_said]
      after:
        - "test -is_in-> part {text: 'Ready? Go!', kind: start, item: '', options: []}"
        - "test {walking: false}"
  - name: go said starts the walk (the HMC agent times it from here)
    given: snapshots/pelea_gug_go_said.yaml
    expect:
      fires: [go_said]
      after: ["test {walking: true, walked: false}"]
  - name: wait_walk says nothing while the patient walks
    given: snapshots/pelea_gug_go_said.yaml
    events: ["plan(action='wait_walk', item='')"]
    expect:
      fires: [go_said, wait_walk]
      after: ["test {walking: true, state: walking}", "test -is_in-> part {kind: start}"]
