# El cribado cognitivo en español, sin pistas: la paciente contesta con sus
# palabras (la fecha de la sesión, el sitio de la clínica); la serie de sietes
# con una equivocación (93, 86, 80, 73, 66: el 80 no es 86 - 7, el 73 sí es 80 - 7).
scenario: mmse-espanol
protocol: mmse
lang: es
patient: {id: P014, name: Carmen}
default: {answer: best, by: voice, after: 3s}
items:
  attention: {says: "noventa y tres, ochenta y seis, ochenta, setenta y tres, sesenta y seis"}
  naming: {says: "un lápiz y un reloj"}
expect:
  status: done
  total: 28  # y la frase escrita, para la revisión del clínico
  pending_review: 1
  items:
    attention: {score: 4}
    naming: {score: 2}
    floor: {score: 1, heard: planta baja}
