# A slow patient: every answer comes after the robot's first wait is over,
# during the second (the options read out again).
scenario: slow-patient
protocol: barthel
patient: {id: P005, name: Antonio}
default: {answer: 2, by: voice, after: 12s}
expect:
  status: done
  answered: 10
  skipped: 0
  total: 50
  items: {feeding: {tries: 2, option: 2}, stairs: {tries: 2, option: 2}}
