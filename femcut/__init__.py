"""femcut: continuum-damage FEM with element erosion for conical-pick rock cutting."""
