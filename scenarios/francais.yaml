# A cooperative patient in French, one late answer by voice.
scenario: francais
protocol: barthel
lang: fr
patient: {id: P011, name: Jeanne}
default: {answer: 3, by: voice, after: 2s}
items:
  bathing:  {answer: 2, by: voice, after: 11s}
  grooming: {answer: 2}
  transfers: {answer: 4}
  mobility: {answer: 4}
expect:
  status: done
  lang: fr
  answered: 10
  total: 100
  items: {bathing: {option: 2, tries: 2}}
