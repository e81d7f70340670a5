# MALFORMED test input: alternator.yaml with a declared output capacity; defect: alternator speeds not increasing
name: Synthetic 28 V / 110 A alternator, V-belt
synthetic: true
pulley_ratio: 3.0
belt_efficiency: 0.95
regulated_voltage_v: 28.0
max_current:
- [1800.0, 54.0]
- [3000.0, 90.0]
- [2500.0, 100.0]
- [6000.0, 110.0]
