"""selfsense.fmus"""
