% LowToHigh: the DSR as facts -> the fluents of the CGA planning model.
%
% Input (from clarc.pelea.lift): node(Name,Type), edge(Src,Dst,Label),
% attr(Name,Key,Value), with names and labels as strings and values as
% strings, numbers or the constants true/false.
% Output: the state at time 0 the domain (asp/cga.lp) plans from. Only what
% the plan needs is lifted: the items not yet done, the live contingencies.

test(T)          :- node(T,"test").
item(I,O)        :- test(T), edge(T,I,"has"), node(I,"item"), attr(I,"order",O).
item(I,0)        :- test(T), edge(T,I,"has"), node(I,"item"), not ordered(I).  % no order: first
ordered(I)       :- attr(I,"order",_).
status(I,S)      :- item(I,_), attr(I,"status",S).
done0(I)         :- status(I,"answered").
done0(I)         :- status(I,"skipped").
done0(I)         :- status(I,"pending_review").  % the clinician scores it, not the robot
skipped0(I)      :- status(I,"skipped").
tries0(I,N)      :- item(I,_), not done0(I), attr(I,"tries",N), N <= 2.
tries0(I,2)      :- item(I,_), not done0(I), attr(I,"tries",N), N > 2.
current(I)       :- test(T), edge(T,I,"current"), item(I,_), not done0(I).

% What the patient did on the item being asked: answered it (an answer is
% there to record), stayed silent, or asked for help.
heard0(I)        :- current(I), node(P,"person"), edge(P,A,"got"), node(A,"status").
silenced0(I)     :- current(I), node(P,"person"), edge(P,A,"none"), node(A,"status").
helped0(I)       :- current(I), node(P,"person"), edge(P,H,"wants"), node(H,"status"),
                    not attr(I,"helped",true).   % one explanation per item
present0         :- node(R,"robot"), node(P,"person"), edge(R,P,"is_with").
called0          :- node(R,"robot"), node(C,"clinician"), edge(R,C,"calls").
flag0(F)         :- test(T), attr(T,F,true), flag(F).
flag("greeted"; "introduced"; "goodbye"; "stored"; "notified").
flag("instructed"; "walking"; "walked").   % the timed test (asp/gug.lp)
