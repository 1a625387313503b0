# The agents of CLARC, in the order the runtime starts them.
#
# name: the agent (its grammar's `agent:`); grammar: looked up in the
# grammar folders (the project's first, see [tool.clarc] grammars);
# module: the factory that builds the agent and its handlers;
# needs: the HAL roles it needs (left out of a run whose profile lacks one);
# uses: the roles it uses when the run has them (opened by its own process).
agents:
  - {name: speech,     grammar: speech.yaml,     module: "clarc.agents.builtins:speech",     needs: [tts], uses: [asr]}
  - {name: panel,      grammar: panel.yaml,      module: "clarc.agents.builtins:panel",      needs: [panel]}
  - {name: tablet,     grammar: tablet.yaml,     module: "clarc.agents.builtins:tablet",     needs: [tablet]}
  - {name: person,     grammar: person.yaml,     module: "clarc.agents.builtins:person",     needs: [camera, vision]}
  - {name: recorder,   grammar: recorder.yaml,   module: "clarc.agents.builtins:recorder",   needs: [camera, recorder]}
  - {name: cognidrive, grammar: cognidrive.yaml, module: "clarc.agents.builtins:cognidrive", needs: [base]}
  - {name: hmc,        grammar: hmc.yaml,        module: "clarc.agents.builtins:hmc",        needs: [body]}
  - {name: safety,     grammar: safety.yaml}     # grammar only: watches for falls, calls the clinician
  - {name: pelea,      grammar: pelea.yaml,      module: "clarc.agents.builtins:pelea"}
