# Answers by touching the chest panel and pressing the tablet, not by voice.
scenario: touch-and-tablet
protocol: barthel
patient: {id: P004, name: Rosa}
default: {answer: 2, by: touch, after: 4s}
items:
  feeding:   {answer: 3, by: tablet, after: 3s}
  bathing:   {answer: 1, by: tablet, after: 5s}
  transfers: {answer: 4, by: voice, after: 2s}
expect:
  status: done
  answered: 10
  total: 60
  items:
    feeding:   {by: tablet, option: 3, score: 10, tries: 1}
    bathing:   {by: tablet, option: 1, score: 0}
    grooming:  {by: touch, option: 2, score: 5}
    transfers: {by: voice, option: 4, score: 15}
