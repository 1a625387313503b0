# A grammar-only agent: when the robot loses sight of the patient, it tells
# the clinician at once (PELEA alone calls only after unanswered items), and
# it notes each skipped item in the session's journal.
agent: absence_watch
rules:
  - name: patient_out_of_view
    description: the robot lost the patient; call the clinician, once per absence
    match: {nodes: {robot: robot, person: person}}
    before: ["robot -lost-> person"]
    action: call_clinician(reason='the patient is out of view')
    after: ["robot -lost-> person"]

  - name: item_skipped
    description: an item was given up; say so in the journal
    match:
      nodes: {item: item}
      where: "$item.status == 'skipped'"
    action: note(text='skipped ' + $item.id)
