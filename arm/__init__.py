"""selfsense.arm"""
