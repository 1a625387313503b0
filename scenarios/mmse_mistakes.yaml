# The cognitive screening scored as the MMSE scores it: a wrong answer or
# "I don't know" is 0 (no cue, no second chance to pick), each word said
# back is a point, and in serial sevens each number seven below the one
# before it is a point, so one slip costs one point (93, 85, 78, 71, 64: 4).
scenario: mmse-mistakes
protocol: mmse
on: 2026-12-17 10:00  # a Thursday: the day the patient's answers name
patient: {id: P013, name: Jorge}
default: {answer: best, by: voice, after: 3s}
items:
  year: {says: "nineteen ninety"}
  season: {says: "I don't know"}
  weekday: {says: "I think it is Monday, no, it is a Thursday"}  # the last said counts
  city: {says: "Barcelona"}
  floor: {silent: true}  # asked twice, the question alone: then skipped
  registration: {says: "key and river"}
  attention: {says: "ninety three, eighty five, seventy eight, seventy one, sixty four"}
  recall: {says: "bread"}
  naming: {says: "a pen and a watch"}
  repetition: {says: "the sun shines on the village"}
expect:
  status: done
  skipped: 1
  total: 19  # 14 from the questions, 5 from the items the robot watches (done right)
  items:
    year: {score: 0, heard: nineteen ninety}
    date: {score: 1}
    season: {score: 0, heard: ""}
    weekday: {score: 1}
    city: {score: 0}
    floor: {status: skipped, tries: 2}
    registration: {score: 2}
    attention: {score: 4}
    recall: {score: 1}
    naming: {score: 1, heard: watch}
    repetition: {score: 0}
  contingencies: {help_requests: 0}
