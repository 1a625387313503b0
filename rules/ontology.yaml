# The CLARC vocabulary: what the agents may write into the DSR.
#
# Every change to the DSR is checked against this file (see DESIGN.md, "The
# DSR"): unknown types, labels or attributes, attributes of the wrong type,
# edges between types a label does not allow, and two labels of one
# exclusive group between the same nodes are rejected.
# Attribute types: str, int, float (ints accepted), number, bool, list,
# array, any. null is accepted for every type ("not known yet").
ontology: 1

types:
  world:
    description: The root frame of the geometric (RT) tree.
  room:
    description: A room of the clinic (Room 1 is where CLARC waits).
    attrs: {name: str}
  robot:
    description: CLARC itself.
    attrs: {name: str, battery: float, lang: str, state: str}
  person:
    description: The patient (or a relative standing in for them).
    attrs: {name: str, id: str, role: str, distance: float, visible: bool, last_seen: float,
            posture: str, eyes_closed: bool}
  clinician:
    description: The clinician who starts the session and validates its results.
    attrs: {name: str, id: str}
  status:
    description: >-
      A status token the agents talk about: speaking, answer, panel, tablet,
      recording, moving, help, attention. Its name says which.
    attrs: {kind: str, text: str, since: float, value: any}
  test:
    description: A CGA test being administered (a protocol run).
    attrs: {protocol: str, lang: str, state: str, current: str, total: int,
            max_total: int, started: float, ended: float, greeted: bool, introduced: bool,
            goodbye: bool, stored: bool, notified: bool,
            # what the robot says, in the session's language (from the protocol file)
            greeting: str, intro: str, call_back: str, goodbye_text: str, notify_text: str,
            # a timed test (Get Up & Go): its sentences, its flags, the time measured
            kind: str, instructions: str, start_text: str, instructed: bool, walking: bool,
            walked: bool, walk_s: float,
            # the observational Get Up & Go: the gait grade (1-5) the HMC agent estimates, and why
            grade: int, gait_speed_m_s: float, gait_stops: int, gait_sway_m: float, gait_turn_s: float,
            gait_rise_s: float, gait_reasons: list, gait_source: str,
            # the test paused (no more questions) until the clinician acknowledges a call
            paused: bool, paused_because: str, acknowledged: bool,
            stopped: bool, stopped_because: str}  # stopped: the clinician's Stop (console)
  test_part:
    description: What the test is doing now (a sentence, a question, its options).
    # open: an open question (no options read out or shown; the patient says the answer)
    # observe: an item the robot watches (eyes, command, copying, writing), shows: the panel's
    # text meanwhile, pictures: what the panel shows (naming, copying)
    attrs: {text: str, spoken: str, failed: str, item: str, kind: str, options: list, tries: int,
            open: bool, observe: str, shows: str, pictures: list}
  item:
    description: One item of a protocol (a Barthel question) and its outcome.
    attrs: {id: str, order: int, text: str, status: str, option: int, score: int,
            tries: int, by: str, options: list, prompt: str, repeat: str, describe: str,
            max_score: int, helped: bool,
            # an open question: the phrases the recogniser listens for, how they score
            # (clarc.pelea.scoring), and the phrases heard (their numbers, in order)
            open: bool, hears: list, rule: str, targets: list, heard: list, heard_text: str,
            # an item the robot watches: what it saw (eyes closed, the stages of the command,
            # the drawing's file), and whether the clinician scores it (review)
            observe: str, shows: str, pictures: list, seen: any, review: bool, drawing: str,
            seen_text: str}
  option:
    description: One answer option of an item.
    attrs: {index: int, text: str, score: int}
  device:
    description: A device of the robot (camera, chest panel, tablet, base, body tracker).
    attrs: {kind: str, state: str, backend: str}
  place:
    description: A named pose the robot can drive to.
    attrs: {name: str}
  joint:
    description: A tracked body joint (HMC, Get Up & Go), placed by its RT edge.
    attrs: {name: str, confidence: float}
  plan:
    description: PELEA's current plan (its steps hang from it).
    open: true
  plan_action:
    description: One step of PELEA's plan; its arguments are attributes.
    open: true

labels:
  RT:
    description: A rigid transform (the pose of the target in the frame of the source).
  # --- the robot's activities (Speech, Panel, Tablet, Recorder, CogniDrive)
  is:
    description: The robot is doing this now.
    between: [[robot, status]]
  is_not:
    description: The robot is not doing this (and is ready to).
    between: [[robot, status]]
  finish:
    description: The robot has finished doing this.
    between: [[robot, status]]
  # --- the patient (Person agent)
  is_with:
    description: The robot is with the person and sees them.
    between: [[robot, person]]
  lost:
    description: The robot has lost sight of the person.
    between: [[robot, person]]
  searching:
    description: The robot is looking for the person.
    between: [[robot, person]]
  # --- answers (Speech, Panel, Tablet)
  waiting:
    description: The robot waits for the person's answer.
    between: [[person, status]]
    attrs: {since: float, item: str}
  got:
    description: The person's answer arrived.
    between: [[person, status]]
    attrs: {value: any, by: str, confidence: float, text: str}
  none:
    description: No answer came in time.
    between: [[person, status]]
    attrs: {item: str}
  wants:
    description: The person asks for something (help, a repeat).
    between: [[person, status]]
    attrs: {what: str}
  # --- the test (PELEA)
  is_in:
    description: The test is at this part; text is what the robot says next.
    between: [[test, test_part]]
    attrs: {text: str, item: str, kind: str, options: list, hears: list}
  has:
    description: Containment (a test has items, an item has options).
    between: [[test, item], [item, option]]
  current:
    description: The item the test is asking now.
    between: [[test, item]]
  performs:
    between: [[person, test]]
  supervises:
    between: [[clinician, test]]
  shows:
    description: A screen (panel or tablet) shows this part of the test.
    between: [[device, test_part]]
    attrs: {text: str, options: list, pictures: list, canvas: bool}
  in:
    between: [[robot, room], [person, room], [clinician, room], [device, robot]]
  calls:
    description: The robot calls for the clinician.
    between: [[robot, clinician]]
    attrs: {reason: str}
  notified:
    between: [[robot, clinician]]
    attrs: {message: str}
  go_to:
    description: CogniDrive is asked to drive the robot to a place.
    between: [[robot, place]]
  arrived:
    between: [[robot, place]]
  uses:
    between: [[robot, device]]
  # --- PELEA's plan
  follows:
    between: [[test, plan]]
  step:
    between: [[plan, plan_action]]
    attrs: {index: int, state: str}
  next:
    between: [[plan_action, plan_action]]

exclusive:
  - {name: activity, labels: [is, is_not, finish], between: [robot, status]}
  - {name: presence, labels: [is_with, lost, searching], between: [robot, person]}
  - {name: answer, labels: [waiting, got, none], between: [person, status]}
  - {name: drive, labels: [go_to, arrived], between: [robot, place]}
