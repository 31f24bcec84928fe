"""The 9-DoF canopy + payload model: state layout, parameters, kernel, integration."""
