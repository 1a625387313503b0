# The timed Get Up & Go: the patient stands up, walks three metres, turns,
# walks back and sits down in 14 s, followed by the (simulated) body tracker;
# asked first, they say they walk without an aid. The walk is steady, a
# little slow (0.72 m/s): the tracker's estimate of the observational grade
# is 2, very slightly abnormal (Mathias 1986), for the clinician to confirm.
scenario: get-up-and-go
protocol: get_up_and_go
patient: {id: P014, name: Mercedes}
items:
  walking_aid: {answer: 1}
walk: 14s
expect:
  status: done
  total: 14.0
  walk_s: 14.0
  band: "risk of falls"  # 13.5 s or more (Shumway-Cook 2000)
  items:
    walking_aid: {score: 0, option: 1}
    grade: {score: 2, by: body}
  gait: {grade: 2, stops: 0, label: very slightly abnormal, estimated: true}
