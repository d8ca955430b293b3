"""ppj_service: the HTTP service of ppj (`ppj serve`)."""
