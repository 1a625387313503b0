# The Get Up & Go, both ways: a patient who walks with a stick (asked before
# the walk), slowly (24 s), stopping twice and swaying 10 cm side to side.
# The timed test says "risk of falls" (20 s or more: mobility problems,
# Podsiadlo & Richardson 1991); the body tracker's estimate of the
# observational grade (Mathias 1986) is abnormal, for the clinician to
# confirm in review.
scenario: get-up-and-go-unsteady
protocol: get_up_and_go
patient: {id: P018, name: Ernesto}
items:
  walking_aid: {answer: 2, by: touch}
walk: 24s
gait: {stops: 2, sway: 0.1}
expect:
  status: done
  walk_s: 24.0
  band: "mobility problems, risk of falls"
  items:
    walking_aid: {score: 1, option: 2, by: touch}
    grade: {score: 5}
  gait: {grade: 5, stops: 2, label: "severely abnormal (at risk of falling during the test)"}
