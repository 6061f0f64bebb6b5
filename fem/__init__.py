"""selfsense.fem"""
