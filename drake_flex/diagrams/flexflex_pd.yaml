# Two flexible links (De Luca and Siciliano's arm) under joint PD: both joints 0 -> 0.5 rad, 10 s
# Same as: python scripts/run_diagram.py --plant flexflex --ctrl pd --duration 10
plant: flexflex
controller: pd
duration: 10.0
