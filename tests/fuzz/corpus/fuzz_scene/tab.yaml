wind:
	phi: 1
