% The timed test's state 0 (see asp/cga_state.lp): included by asp/gug.lp.
#defined present0/0.
#defined flag0/1.
holds(F,0) :- flag0(S), fluent(F,S).
holds(present,0) :- present0.
fluent(greeted,"greeted"; introduced,"introduced"; instructed,"instructed"; walking,"walking";
       walked,"walked"; goodbye,"goodbye"; stored,"stored"; notified,"notified").
