% The CGA planning model's state 0: the fluents that hold in the DSR now,
% from asp/lift.lp's output. Included by asp/cga.lp; PELEA's Monitoring
% grounds only lift.lp and this file to observe the DSR after a change.
#defined heard0/1.
#defined silenced0/1.
#defined helped0/1.
#defined called0/0.
#defined present0/0.
#defined skipped0/1.
#defined tries0/2.
#defined flag0/1.
holds(greeted,0)    :- flag0("greeted").
holds(introduced,0) :- flag0("introduced").
holds(goodbye,0)    :- flag0("goodbye").
holds(stored,0)     :- flag0("stored").
holds(notified,0)   :- flag0("notified").
holds(present,0)    :- present0.
holds(called,0)     :- called0.
holds(done(I),0)    :- done0(I).
holds(skipped(I),0) :- skipped0(I).
holds(heard(I),0)   :- heard0(I).
holds(silenced(I),0):- silenced0(I).
holds(helped(I),0)  :- helped0(I).
holds(tries(I,N),0) :- tries0(I,N).
holds(tries(I,0),0) :- item(I,_), not done0(I), not tries_known(I).
tries_known(I)      :- tries0(I,_).

% Skipped items counted up to two (what the clinician rule needs), as a fluent.
holds(skips(N),0) :- N = #count{ I : skipped0(I) }, N < 2.
holds(skips(2),0) :- #count{ I : skipped0(I) } >= 2.
