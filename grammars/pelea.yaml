# PELEA's HighToLow: how each action of the plan is written into the DSR.
#
# The High Level Executive (clarc/pelea/executive.py) takes the next action
# of the plan and delivers it to this grammar as the event
# plan(action=..., item=...); the rule for that action edits the DSR, and
# the other agents take it from there (Speech says the new sentence, the
# Panel and the Tablet show the options, ...). Monitoring then watches the
# lifted state for the action's expected effects. The rules without `on:`
# turn "the robot has said it" into the flags the planning model knows.
agent: pelea
rules:
  # ------------------------------------------------ the test's sentences --
  - name: greet
    description: greet the patient by name
    on: plan(action='greet')
    match: {nodes: {test: test, part: test_part}, edges: ["test -is_in-> part"]}
    after:
      - "test -is_in-> part {text: $test.greeting, kind: 'greet', item: '', options: []}"
      - "part {spoken: '', failed: '', kind: 'greet', item: ''}"

  - name: introduce
    description: explain the test and how to answer
    on: plan(action='introduce')
    match: {nodes: {test: test, part: test_part}, edges: ["test -is_in-> part"]}
    after:
      - "test -is_in-> part {text: $test.intro, kind: 'introduce', item: '', options: []}"
      - "part {spoken: '', failed: '', kind: 'introduce', item: ''}"

  - name: goodbye
    description: thank the patient and say goodbye
    on: plan(action='goodbye')
    match: {nodes: {test: test, part: test_part}, edges: ["test -is_in-> part"]}
    after:
      - "test -is_in-> part {text: $test.goodbye_text, kind: 'goodbye', item: '', options: []}"
      - "part {spoken: '', failed: '', kind: 'goodbye', item: ''}"

  - name: call_back
    description: the patient is out of view; stop waiting and call them back
    on: plan(action='call_back')
    match:
      nodes: {test: test, part: test_part, person: person, answer: {type: status, name: answer}}
      edges: ["test -is_in-> part"]
    after:
      - "test -is_in-> part {text: $test.call_back, kind: 'call_back', item: '', options: []}"
      - "part {spoken: '', failed: '', kind: 'call_back', item: ''}"
      - "!person -waiting-> answer"

  - name: greeting_said
    match:
      nodes: {robot: robot, speaking: {type: status, name: speaking}, test: test, part: test_part}
      edges: ["test -is_in-> part {kind: 'greet', text: $text}", "robot -finish-> speaking"]
      where: "$part.spoken == $text and $test.greeted != true"
    after: ["test {greeted: true}"]

  - name: introduction_said
    match:
      nodes: {robot: robot, speaking: {type: status, name: speaking}, test: test, part: test_part}
      edges: ["test -is_in-> part {kind: 'introduce', text: $text}", "robot -finish-> speaking"]
      where: "$part.spoken == $text and $test.introduced != true"
    after: ["test {introduced: true}"]

  - name: goodbye_said
    match:
      nodes: {robot: robot, speaking: {type: status, name: speaking}, test: test, part: test_part}
      edges: ["test -is_in-> part {kind: 'goodbye', text: $text}", "robot -finish-> speaking"]
      where: "$part.spoken == $text and $test.goodbye != true"
    after: ["test {goodbye: true}"]

  # ------------------------------------- the timed test (Get Up & Go) ----
  - name: instruct
    description: tell the patient what the walking test is
    on: plan(action='instruct')
    match: {nodes: {test: test, part: test_part}, edges: ["test -is_in-> part"]}
    after:
      - "test -is_in-> part {text: $test.instructions, kind: 'instruct', item: '', options: []}"
      - "part {spoken: '', failed: '', kind: 'instruct', item: ''}"

  - name: start_walk
    description: say "go"; the walk is timed from then (the HMC agent measures it)
    on: plan(action='start_walk')
    match: {nodes: {test: test, part: test_part}, edges: ["test -is_in-> part"]}
    after:
      - "test -is_in-> part {text: $test.start_text, kind: 'start', item: '', options: []}"
      - "part {spoken: '', failed: '', kind: 'start', item: ''}"

  - name: wait_walk
    description: the walk is under way; nothing to say until the patient sits down again
    on: plan(action='wait_walk')
    match: {nodes: {test: test}}
    after: ["test {state: 'walking'}"]

  - name: instructions_said
    match:
      nodes: {robot: robot, speaking: {type: status, name: speaking}, test: test, part: test_part}
      edges: ["test -is_in-> part {kind: 'instruct', text: $text}", "robot -finish-> speaking"]
      where: "$part.spoken == $text and $test.instructed != true"
    after: ["test {instructed: true}"]

  - name: go_said
    match:
      nodes: {robot: robot, speaking: {type: status, name: speaking}, test: test, part: test_part}
      edges: ["test -is_in-> part {kind: 'start', text: $text}", "robot -finish-> speaking"]
      where: "$part.spoken == $text and $test.walking != true"
    after: ["test {walking: true}"]

  # -------------------------------------------------------- the items ----
  - name: ask
    description: ask an item (the panel and the tablet show its options)
    on: plan(action='ask', item=$item)
    match:
      nodes: {test: test, part: test_part, item: item}
      edges: ["test -is_in-> part", "test -has-> item"]
    after:
      - "test -is_in-> part {text: $item.prompt, kind: 'question', item: $item.id, options: $item.options, hears: $item.hears}"
      - "part {spoken: '', failed: '', kind: 'question', item: $item.id, open: $item.open, observe: $item.observe, shows: $item.shows, pictures: $item.pictures}"
      - "test -current-> item"
      - "item {tries: 1, status: 'asking'}"

  - name: repeat_options
    description: "after a silence: read the options out (second and last try)"
    on: plan(action='repeat_options', item=$item)
    match:
      nodes: {test: test, part: test_part, item: item, person: person,
              answer: {type: status, name: answer},
              help: {type: status, name: help}}
      edges: ["test -is_in-> part", "test -current-> item", "person -none-> answer"]
    after:
      - "test -is_in-> part {text: $item.repeat, kind: 'question', item: $item.id, options: $item.options, hears: $item.hears}"
      - "part {spoken: '', failed: '', kind: 'question', item: $item.id, open: $item.open, observe: $item.observe, shows: $item.shows, pictures: $item.pictures}"
      - "item {tries: 2}"
      - "!person -none-> answer"
      - "!person -wants-> help"

  - name: describe_options
    description: the patient asked for help; explain the question and its options
    on: plan(action='describe_options', item=$item)
    match:
      nodes: {test: test, part: test_part, item: item, person: person,
              answer: {type: status, name: answer}, help: {type: status, name: help}}
      edges: ["test -is_in-> part", "test -current-> item", "person -wants-> help"]
    after:
      - "test -is_in-> part {text: $item.describe, kind: 'question', item: $item.id, options: $item.options, hears: $item.hears}"
      - "part {spoken: '', failed: '', kind: 'question', item: $item.id, open: $item.open, observe: $item.observe, shows: $item.shows, pictures: $item.pictures}"
      - "item {helped: true}"   # once per item: a second request waits for the answer
      - "!person -wants-> help"
      - "!person -waiting-> answer"

  - name: repeat_question
    description: ask the item again (the patient missed it); no try is counted
    on: plan(action='repeat_question', item=$item)
    match:
      nodes: {test: test, part: test_part, item: item, person: person,
              answer: {type: status, name: answer}}
      edges: ["test -is_in-> part", "test -current-> item"]
    after:
      - "test -is_in-> part {text: $item.prompt, kind: 'question', item: $item.id, options: $item.options, hears: $item.hears}"
      - "part {spoken: '', failed: '', kind: 'question', item: $item.id, open: $item.open, observe: $item.observe, shows: $item.shows, pictures: $item.pictures}"
      - "!person -waiting-> answer"

  - name: record_answer
    description: the answer is one of the item's options; keep it and its score
    on: plan(action='record_answer', item=$item)
    match:
      nodes: {test: test, part: test_part, item: item, option: option, person: person,
              answer: {type: status, name: answer},
              help: {type: status, name: help}}
      edges: ["test -is_in-> part", "test -current-> item", "item -has-> option",
              "person -got-> answer {value: $value, by: $by}"]
      where: "$option.index == $value and $item.open != true and not $item.observe"
    after:
      - "item {status: 'answered', option: $value, score: $option.score, by: $by}"
      - "test -is_in-> part {text: '', kind: 'idle', item: '', options: []}"
      - "part {kind: 'idle', item: ''}"
      - "!test -current-> item"
      - "!person -got-> answer"
      - "!person -wants-> help"

  - name: answer_not_an_option
    description: "an answer that is none of the item's options was not understood: as a silence"
    on: plan(action='record_answer', item=$item)
    match:
      nodes: {test: test, item: item, person: person, answer: {type: status, name: answer}}
      edges: ["test -current-> item", "person -got-> answer {value: $value}"]
      where: "$item.open != true and not $item.observe"
      not:
        - nodes: {opt: option}
          edges: ["item -has-> opt"]
          where: "$opt.index == $value"
    after: ["!person -got-> answer", "person -none-> answer"]  # noqa: C401 (a silence, said by Speech or PELEA)

  - name: record_open_answer
    description: "an open question: score the words the patient said, and keep them"
    on: plan(action='record_answer', item=$item)
    match:
      nodes: {test: test, part: test_part, item: {type: item, attrs: {open: true}}, person: person,
              answer: {type: status, name: answer},
              help: {type: status, name: help}}
      edges: ["test -is_in-> part", "test -current-> item",
              "person -got-> answer {value: $value, by: $by}"]
    action: score(item=$item, heard=$value) -> $score
    after:
      - "item {status: 'answered', option: null, score: $score, by: $by, heard: $value}"
      - "test -is_in-> part {text: '', kind: 'idle', item: '', options: []}"
      - "part {kind: 'idle', item: '', open: false, pictures: []}"
      - "!test -current-> item"
      - "!person -got-> answer"
      - "!person -wants-> help"

  - name: record_observation
    description: "an item the robot watches (eyes, the command, a copied drawing): score what it saw"
    on: plan(action='record_answer', item=$item)
    match:
      nodes: {test: test, part: test_part, item: item, person: person,
              answer: {type: status, name: answer},
              help: {type: status, name: help}}
      edges: ["test -is_in-> part", "test -current-> item",
              "person -got-> answer {value: $value, by: $by}"]
      where: "$item.observe and ($item.review != true or len($value) == 0)"   # a blank page: 0
    action: score(item=$item, heard=$value) -> $score
    after:
      - "item {status: 'answered', option: null, score: $score, by: $by, seen: $value}"
      - "test -is_in-> part {text: '', kind: 'idle', item: '', options: []}"
      - "part {kind: 'idle', item: '', observe: '', shows: '', pictures: []}"
      - "!test -current-> item"
      - "!person -got-> answer"
      - "!person -wants-> help"

  - name: keep_for_review
    description: "a sentence written on the tablet: kept for the clinician, who scores it in review"
    on: plan(action='record_answer', item=$item)
    match:
      nodes: {test: test, part: test_part, item: item, person: person,
              answer: {type: status, name: answer},
              help: {type: status, name: help}}
      edges: ["test -is_in-> part", "test -current-> item",
              "person -got-> answer {value: $value, by: $by}"]
      where: "$item.observe and $item.review == true and len($value) > 0"
    after:
      - "item {status: 'pending_review', option: null, score: null, by: $by, seen: $value}"
      - "test -is_in-> part {text: '', kind: 'idle', item: '', options: []}"
      - "part {kind: 'idle', item: '', observe: '', shows: '', pictures: []}"
      - "!test -current-> item"
      - "!person -got-> answer"
      - "!person -wants-> help"

  - name: skip_item
    description: two silences; the item stays without a score
    on: plan(action='skip_item', item=$item)
    match:
      nodes: {test: test, part: test_part, item: item, person: person,
              answer: {type: status, name: answer},
              help: {type: status, name: help}}
      edges: ["test -is_in-> part", "test -current-> item", "person -none-> answer"]
    after:
      - "item {status: 'skipped', option: null, score: null, by: null}"
      - "test -is_in-> part {text: '', kind: 'idle', item: '', options: []}"
      - "part {kind: 'idle', item: '', observe: '', shows: '', pictures: []}"
      - "!test -current-> item"
      - "!person -none-> answer"
      - "!person -wants-> help"

  # ----------------------------------------------- the clinician, results --
  - name: call_clinician
    description: two unanswered items; call the clinician
    on: plan(action='call_clinician')
    match: {nodes: {robot: robot, clinician: clinician}}
    action: call(reason='two unanswered items')
    after: ["robot -calls-> clinician {reason: 'two unanswered items'}"]  # noqa: C401 (Safety calls for a fall)

  - name: store_results
    description: store the results in the CGAmed store for the clinician to validate
    on: plan(action='store_results')
    match: {nodes: {test: test}}
    action: store(test=$test) -> $total
    after: ["test {stored: true, total: $total}"]

  - name: notify_clinician
    description: tell the clinician the results wait for validation
    on: plan(action='notify_clinician')
    match: {nodes: {robot: robot, clinician: clinician, test: test}}
    action: notify(test=$test) -> $message
    after: ["robot -notified-> clinician {message: $message}", "test {notified: true}"]
