"""What tests and benchmarks share: independent oracles that generate data with a known truth.

Nothing here is used by the controller or the calibration; it is shipped so that a user can try the tools on data
whose answer is known (docs/calibration.md, "Trying it without a lab").
"""
