"""The lab: what uses the run library to study, compare and publish — sweeps, peers, studies,
benchmarks, the software GA and its experiments, and the published results. The run library
(the rest of ``evohw.host``) never imports it."""
