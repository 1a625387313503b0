# The items of the cognitive screening the robot watches, done poorly: the
# patient does not close the eyes on reading "CLOSE YOUR EYES" (0 of 1),
# takes the paper in the left hand, folds it and never puts it down (1 of
# 3: the fold), copies two pentagons that do not touch (0 of 1) and leaves
# the writing page blank (0 of 1: nothing to review). The questions are all
# answered right (24), so the total is 25 of 30, interpreted at once.
scenario: mmse-watched
protocol: mmse
patient: {id: P017, name: Rosa}
default: {answer: best, by: voice, after: 3s}
items:
  reading: {closes_eyes: false}
  command: {does: [take_left, fold], after: 2s}
  copying: {draws: apart, after: 20s}
  writing: {silent: true}
expect:
  status: done
  total: 25
  pending_review: 0
  band: no cognitive impairment detected
  items:
    reading: {score: 0, seen: did not close the eyes}
    command: {score: 1, seen: "took the paper in the left hand, folded it"}
    copying: {score: 0}
    writing: {score: 0, seen: left the page blank}
