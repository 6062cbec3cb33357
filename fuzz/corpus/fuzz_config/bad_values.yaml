duration_s: .nan
rates: {controller_hz: 100, plant_hz: 250}
