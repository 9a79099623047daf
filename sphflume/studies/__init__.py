"""Studies: harnesses that run models (a resolution study, the standing-wave tank) and judge
what they give; sphflume.probes and sphflume.analysis only measure."""
