% The timed test's state 0 (see asp/cga_state.lp): included by asp/gug.lp.
#defined present0/0.
#defined flag0/1.
holds(F,0) :- flag0(S), fluent(F,S).
holds(present,0) :- present0.
fluent(greeted,"greeted"; introduced,"introduced"; instructed,"instructed"; walking,"walking";
       walked,"walked"; goodbye,"goodbye"; stored,"stored"; notified,"notified").
% The questions before the walk (lift.lp): their tries and what the patient did.
#defined heard0/1.
#defined silenced0/1.
#defined helped0/1.
#defined tries0/2.
#defined item/2.
#defined done0/1.
holds(done(I),0)     :- done0(I), item(I,_).
holds(heard(I),0)    :- heard0(I).
holds(silenced(I),0) :- silenced0(I).
holds(helped(I),0)   :- helped0(I).
holds(tries(I,N),0)  :- tries0(I,N).
holds(tries(I,0),0)  :- item(I,_), not done0(I), not tries_known(I).
tries_known(I)       :- tries0(I,_).
