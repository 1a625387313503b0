# Words the recogniser cannot match to an option: the wait ends in silence,
# the options are repeated, and the second answer is taken.
scenario: misheard
protocol: barthel
patient: {id: P007, name: Jose}
default: {answer: worst, by: voice, after: 2s}
items:
  bowels:   {says: "banana", then: {answer: 3, by: tablet}}
  bladder:  {says: "what a lovely day", then: {answer: 2, by: voice}}
  mobility: {says: "banana", then: {says: "potato"}}   # misheard twice: skipped
expect:
  status: done
  answered: 9
  skipped: 1
  total: 15
  items:
    bowels:   {option: 3, score: 10, by: tablet, tries: 2}
    bladder:  {option: 2, score: 5, by: voice, tries: 2}
    mobility: {status: skipped, tries: 2}
